<?xml version="1.0"?>
<package format="2">
  <name>erazem_world</name>
  <version>0.1.0</version>
  <description>Pure library: world loader and validation, procedural faces, map generation, the face gallery (no pybullet).</description>
  <maintainer email="erazem@example.org">Erazem developers</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>erazem_geometry</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
</package>
