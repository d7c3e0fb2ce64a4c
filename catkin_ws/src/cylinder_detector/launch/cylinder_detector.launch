<!-- The cylinder detector alone, every parameter from config/cylinder_detector.yaml
     (launch/perception.launch starts it with the other detectors). -->
<launch>
  <node pkg="cylinder_detector" type="cylinder_detector_node.py" name="cylinder_detector" output="screen" respawn="true" respawn_delay="2">
    <rosparam command="load" file="$(find cylinder_detector)/config/cylinder_detector.yaml"/>
  </node>
</launch>
