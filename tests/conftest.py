"""Shared pytest fixtures. Integration tests run as rostest test nodes
(catkin_ws/src/erazem_tests): rostest has started the master and the nodes under test."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="module")
def ros_node():
    """Initialise rospy for the test process (once per process: one test file per rostest)."""
    import rosgraph
    import rospy

    if not rosgraph.is_master_online():
        pytest.fail(
            "no ROS master: an integration test runs as the test node of its rostest file, "
            "e.g. rostest erazem_tests map_server.test (catkin_ws/src/erazem_tests/test/)",
            pytrace=False,
        )

    rospy.init_node("erazem_test", anonymous=True, disable_signals=True)
    yield rospy
    rospy.signal_shutdown("test module finished")
