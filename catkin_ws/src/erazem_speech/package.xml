<?xml version="1.0"?>
<package format="2">
  <name>erazem_speech</name>
  <version>0.1.0</version>
  <description>The robot's speech recognition: the recogniser library and the listener (pocketsphinx, /speech/audio to /speech/heard) and the microphone capture; synthesis lives in erazem_voice.</description>
  <maintainer email="erazem@example.org">Erazem developers</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>erazem_msgs</exec_depend>
  <exec_depend>erazem_ros</exec_depend>
  <exec_depend>erazem_world</exec_depend>
  <!-- the sound maths (16 kHz int16, check_audio) shared with the simulator -->
  <exec_depend>erazem_voice</exec_depend>
</package>
