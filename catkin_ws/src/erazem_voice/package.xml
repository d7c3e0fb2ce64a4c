<?xml version="1.0"?>
<package format="2">
  <name>erazem_voice</name>
  <version>0.1.0</version>
  <description>Pure library of speech synthesis and sound, shared by the robot and the simulator: 16 kHz WAV and mixing maths, espeak-ng voices, the numbered WAV file names (no rospy, no recognition).</description>
  <maintainer email="erazem@example.org">Erazem developers</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
</package>
