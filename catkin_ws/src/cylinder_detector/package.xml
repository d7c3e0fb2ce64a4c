<?xml version="1.0"?>
<package format="2">
  <name>cylinder_detector</name>
  <version>0.1.0</version>
  <description>PCL RANSAC cylinder detection, colour and approach point.</description>
  <maintainer email="erazem@example.org">Erazem developers</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>erazem_msgs</exec_depend>
  <exec_depend>erazem_geometry</exec_depend>
  <exec_depend>erazem_ros</exec_depend>
  <exec_depend>erazem_colour</exec_depend>
</package>
