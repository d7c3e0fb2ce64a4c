<?xml version="1.0"?>
<!-- The face detector alone: roslaunch face_detector face_detector.launch world:=NAME
     Needs camera topics, /map and tf map -> camera_rgb_optical_frame (sim.launch + a localiser). -->
<launch>
  <!-- World: a name under worlds/ or a path; its face gallery trains the recogniser's SVM. -->
  <arg name="world" default="default"/>
  <!-- exact or approximate rgb/depth synchronisation. -->
  <arg name="sync" default="exact"/>

  <node pkg="face_detector" type="face_detector_node.py" name="face_detector" output="screen" respawn="true" respawn_delay="2">
    <rosparam command="load" file="$(find face_detector)/config/face_detector.yaml"/>
    <param name="world" value="$(arg world)"/>
    <param name="sync" value="$(arg sync)"/>
  </node>
</launch>
