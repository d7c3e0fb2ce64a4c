<?xml version="1.0"?>
<package format="2">
  <name>pybullet_bridge</name>
  <version>0.1.0</version>
  <description>The simulator: builds an Erazem world in PyBullet with a TurtleBot-like robot, Kinect, arm and people, in sim time.</description>
  <maintainer email="erazem@example.org">Erazem developers</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>cv_bridge</exec_depend>
  <exec_depend>genpy</exec_depend>
  <exec_depend>erazem_geometry</exec_depend>
  <exec_depend>erazem_world</exec_depend>
  <!-- people_voice: the people's voices (erazem_voice) in room noise (speaker.py), on erazem_msgs/Audio -->
  <exec_depend>erazem_msgs</exec_depend>
  <exec_depend>erazem_ros</exec_depend>
  <exec_depend>erazem_voice</exec_depend>
</package>
