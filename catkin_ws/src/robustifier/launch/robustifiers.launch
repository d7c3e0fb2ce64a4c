<!-- The three robustifiers (faces, rings, cylinders), one node each, every
     parameter from config/robustifier_<type>s.yaml. launch/perception.launch
     includes this with the detectors; tests start it alone. -->
<launch>
  <!-- The devel-space relays of catkin_install_python are pinned to /usr/bin/python3,
       which cannot import the venv's scipy; run them with the venv's interpreter. -->
  <arg name="python" default="python3" doc="interpreter for the node scripts (the venv's python3)"/>
  <node pkg="robustifier" type="robustifier.py" name="robustifier_faces" output="screen" launch-prefix="$(arg python)">
    <rosparam command="load" file="$(find robustifier)/config/robustifier_faces.yaml"/>
  </node>
  <node pkg="robustifier" type="robustifier.py" name="robustifier_rings" output="screen" launch-prefix="$(arg python)">
    <rosparam command="load" file="$(find robustifier)/config/robustifier_rings.yaml"/>
  </node>
  <node pkg="robustifier" type="robustifier.py" name="robustifier_cylinders" output="screen" launch-prefix="$(arg python)">
    <rosparam command="load" file="$(find robustifier)/config/robustifier_cylinders.yaml"/>
  </node>
</launch>
