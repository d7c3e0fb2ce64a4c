<?xml version="1.0"?>
<package format="2">
  <name>brain</name>
  <version>0.1.0</version>
  <description>The finite-state automaton that runs the match-maker task, the greeter and the dialogue.</description>
  <maintainer email="erazem@example.org">Erazem developers</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>erazem_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>erazem_geometry</exec_depend>
  <exec_depend>erazem_ros</exec_depend>
  <exec_depend>erazem_world</exec_depend>
  <exec_depend>erazem_voice</exec_depend>
  <exec_depend>movement</exec_depend>
  <exec_depend>navigation</exec_depend>
</package>
