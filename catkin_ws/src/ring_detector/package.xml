<?xml version="1.0"?>
<package format="2">
  <name>ring_detector</name>
  <version>0.1.0</version>
  <description>Ring detection in depth images, colour and approach point.</description>
  <maintainer email="erazem@example.org">Erazem developers</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>message_filters</exec_depend>
  <exec_depend>cv_bridge</exec_depend>
  <exec_depend>image_geometry</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>erazem_msgs</exec_depend>
  <exec_depend>erazem_geometry</exec_depend>
  <exec_depend>erazem_ros</exec_depend>
  <exec_depend>erazem_colour</exec_depend>
</package>
