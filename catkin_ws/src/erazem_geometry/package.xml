<?xml version="1.0"?>
<package format="2">
  <name>erazem_geometry</name>
  <version>0.1.0</version>
  <description>Pure library: pinhole camera model, frames, occupancy-map geometry (world-to-map, nearest wall, Hough wall line, normals, approach points, push-off-walls).</description>
  <maintainer email="erazem@example.org">Erazem developers</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>geometry_msgs</exec_depend>
</package>
