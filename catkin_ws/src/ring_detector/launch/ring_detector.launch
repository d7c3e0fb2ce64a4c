<!-- The ring detector alone, every parameter from config/ring_detector.yaml
     (launch/perception.launch starts it with the other detectors).
     launch-prefix: catkin's devel wrapper runs /usr/bin/python3; the python3 on PATH (the venv,
     via env.sh) has scikit-learn and cv2. -->
<launch>
  <node pkg="ring_detector" type="ring_detector.py" name="ring_detector" output="screen"
        launch-prefix="python3">
    <rosparam command="load" file="$(find ring_detector)/config/ring_detector.yaml"/>
  </node>
</launch>
