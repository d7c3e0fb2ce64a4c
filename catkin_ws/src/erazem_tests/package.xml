<?xml version="1.0"?>
<package format="2">
  <name>erazem_tests</name>
  <version>0.1.0</version>
  <description>The integration tests as rostest files: each test/*.test starts the nodes under test from the project's own launch files and runs one pytest file of tests/integration as its test node.</description>
  <maintainer email="erazem@example.org">Erazem developers</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>pybullet_bridge</test_depend>
  <test_depend>navigation</test_depend>
  <test_depend>face_detector</test_depend>
  <test_depend>ring_detector</test_depend>
  <test_depend>cylinder_detector</test_depend>
  <test_depend>robustifier</test_depend>
  <test_depend>movement</test_depend>
  <test_depend>brain</test_depend>
  <test_depend>erazem_speech</test_depend>
  <test_depend>erazem_msgs</test_depend>
  <test_depend>erazem_world</test_depend>
  <test_depend>erazem_geometry</test_depend>
</package>
