<?xml version="1.0"?>
<!-- The robot's listener alone: roslaunch erazem_speech listener.launch
     /speech/audio (erazem_msgs/Audio) -> pocketsphinx -> /speech/heard; parameters in config/listener.yaml. -->
<launch>
  <!-- Recogniser mode: domain_lm (chosen), generic, grammar or keywords. -->
  <arg name="mode" default="domain_lm"/>
  <node pkg="erazem_speech" type="listener.py" name="listener" output="screen" respawn="true" respawn_delay="2">
    <rosparam command="load" file="$(find erazem_speech)/config/listener.yaml"/>
    <param name="mode" value="$(arg mode)"/>
  </node>
</launch>
