<?xml version="1.0"?>
<!-- The greeter alone: roslaunch brain greeter.launch [output_dir:=DIR] [sink:=auto|device|wav]
     Speaks every sentence on /greeter/say (espeak-ng) and logs it; parameters in config/greeter.yaml. -->
<launch>
  <!-- Folder for the WAV files when there is no sound device; empty: $ROS_HOME/greeter. -->
  <arg name="output_dir" default=""/>
  <!-- auto: the sound device when there is one, else WAV files; device; wav. -->
  <arg name="sink" default="auto"/>

  <node pkg="brain" type="greeter.py" name="greeter" output="screen" respawn="true" respawn_delay="2">
    <rosparam command="load" file="$(find brain)/config/greeter.yaml"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="sink" value="$(arg sink)"/>
  </node>
</launch>
