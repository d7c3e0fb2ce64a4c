<!-- The ring detector alone, every parameter from config/ring_detector.yaml
     (launch/perception.launch starts it with the other detectors). -->
<launch>
  <node pkg="ring_detector" type="ring_detector_node.py" name="ring_detector" output="screen" respawn="true" respawn_delay="2">
    <rosparam command="load" file="$(find ring_detector)/config/ring_detector.yaml"/>
  </node>
</launch>
