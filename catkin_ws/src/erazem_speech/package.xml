<?xml version="1.0"?>
<package format="2">
  <name>erazem_speech</name>
  <version>0.1.0</version>
  <description>Speech as sound: the audio, voice and recogniser library and the robot's listener (pocketsphinx, /speech/audio to /speech/heard); the simulator's people_voice node (pybullet_bridge) speaks with its voices.</description>
  <maintainer email="erazem@example.org">Erazem developers</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>erazem_msgs</exec_depend>
  <exec_depend>erazem_world</exec_depend>
  <!-- brain.voice numbers the WAV files; brain.dialogue's parsers score the recogniser (evaluation) -->
  <exec_depend>brain</exec_depend>
  <!-- evaluation (tests and bench_speech only) also reads the simulator's answer templates
       (pybullet_bridge.people); no test_depend on pybullet_bridge: it exec-depends on this
       package (people_voice), and catkin would see a cycle -->
</package>
