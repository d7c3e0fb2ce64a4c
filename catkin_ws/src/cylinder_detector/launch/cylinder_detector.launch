<!-- The cylinder detector alone, every parameter from config/cylinder_detector.yaml
     (launch/perception.launch starts it with the other detectors).
     launch-prefix: catkin's devel wrapper runs /usr/bin/python3; the python3 on PATH (the venv,
     via env.sh) has scikit-learn and cv2. -->
<launch>
  <node pkg="cylinder_detector" type="cylinder_detector.py" name="cylinder_detector" output="screen"
        launch-prefix="python3">
    <rosparam command="load" file="$(find cylinder_detector)/config/cylinder_detector.yaml"/>
  </node>
</launch>
