<?xml version="1.0"?>
<!-- A person answers by voice: the sound card (microphone) and the robot's listener.
     roslaunch erazem_speech microphone.launch; parameters in config/microphone.yaml. -->
<launch>
  <node pkg="erazem_speech" type="microphone.py" name="microphone" output="screen">
    <rosparam command="load" file="$(find erazem_speech)/config/microphone.yaml"/>
  </node>
</launch>
