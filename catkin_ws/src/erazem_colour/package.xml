<?xml version="1.0"?>
<package format="2">
  <name>erazem_colour</name>
  <version>0.1.0</version>
  <description>Pure library: colour classifier (six labels) shared by the ring and cylinder detectors, and its samples (rendered by bench/colour_samples.py).</description>
  <maintainer email="erazem@example.org">Erazem developers</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>erazem_world</exec_depend>
</package>
