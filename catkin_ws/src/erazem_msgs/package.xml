<?xml version="1.0"?>
<package format="2">
  <name>erazem_msgs</name>
  <version>0.1.0</version>
  <description>Messages of the Erazem robot: ObjectDetection, Audio (16 kHz mono sound) and the movement controller's MovementTask action.</description>
  <maintainer email="erazem@example.org">Erazem developers</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>actionlib_msgs</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
