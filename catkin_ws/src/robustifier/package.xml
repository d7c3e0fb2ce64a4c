<?xml version="1.0"?>
<package format="2">
  <name>robustifier</name>
  <version>0.1.0</version>
  <description>Clusters raw detections into trusted objects with robust position and approach-point estimates.</description>
  <maintainer email="erazem@example.org">Erazem developers</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>erazem_msgs</exec_depend>
  <exec_depend>erazem_geometry</exec_depend>
  <exec_depend>erazem_ros</exec_depend>
  <exec_depend>erazem_world</exec_depend>
</package>
