<?xml version="1.0"?>
<package format="2">
  <name>erazem_colour</name>
  <version>0.1.0</version>
  <description>Pure library: colour classifier (six labels) shared by the ring and cylinder detectors, and its training.</description>
  <maintainer email="erazem@example.org">Erazem developers</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <!-- train.py renders samples with the simulator's scene and Kinect code -->
  <exec_depend>erazem_geometry</exec_depend>
  <exec_depend>erazem_world</exec_depend>
  <exec_depend>pybullet_bridge</exec_depend>
</package>
