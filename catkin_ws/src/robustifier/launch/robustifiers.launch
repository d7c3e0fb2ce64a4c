<!-- The three robustifiers (faces, rings, cylinders), one node each, every
     parameter from config/robustifier_<type>s.yaml. launch/perception.launch
     includes this with the detectors; tests start it alone. -->
<launch>
  <node pkg="robustifier" type="robustifier_node.py" name="robustifier_faces" output="screen" respawn="true" respawn_delay="2">
    <rosparam command="load" file="$(find robustifier)/config/robustifier_faces.yaml"/>
  </node>
  <node pkg="robustifier" type="robustifier_node.py" name="robustifier_rings" output="screen" respawn="true" respawn_delay="2">
    <rosparam command="load" file="$(find robustifier)/config/robustifier_rings.yaml"/>
  </node>
  <node pkg="robustifier" type="robustifier_node.py" name="robustifier_cylinders" output="screen" respawn="true" respawn_delay="2">
    <rosparam command="load" file="$(find robustifier)/config/robustifier_cylinders.yaml"/>
  </node>
</launch>
