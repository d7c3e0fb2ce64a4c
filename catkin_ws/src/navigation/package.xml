<?xml version="1.0"?>
<package format="2">
  <name>navigation</name>
  <version>0.1.0</version>
  <description>map_server, an amcl-like localiser and a move_base-like planner.</description>
  <maintainer email="erazem@example.org">Erazem developers</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>move_base_msgs</exec_depend>
  <exec_depend>erazem_geometry</exec_depend>
  <exec_depend>erazem_ros</exec_depend>
  <exec_depend>erazem_world</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-skimage</exec_depend>
</package>
