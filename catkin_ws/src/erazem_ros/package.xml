<?xml version="1.0"?>
<package format="2">
  <name>erazem_ros</name>
  <version>0.1.0</version>
  <description>Generic ROS helpers shared by the nodes: the typed parameter loader, the actionlib client without its false ERROR, respawn bookkeeping, the ObjectDetection builder.</description>
  <maintainer email="erazem@example.org">Erazem developers</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>move_base_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>message_filters</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>actionlib_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>cv_bridge</exec_depend>
  <exec_depend>erazem_msgs</exec_depend>
  <exec_depend>erazem_geometry</exec_depend>
</package>
