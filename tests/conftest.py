"""Shared pytest fixtures; the ROS harness lives in tests/harness.py."""

from __future__ import annotations

import os
import signal

import pytest

from harness import RosMaster

INTEGRATION_MODULE_TIMEOUT_S = int(os.environ.get("ERAZEM_TEST_TIMEOUT_S", "900"))


def _on_alarm(signum, frame):
    raise TimeoutError(
        f"integration test module exceeded its hard time-out of {INTEGRATION_MODULE_TIMEOUT_S} s"
    )


@pytest.fixture(scope="module")
def ros_master():
    """A private roscore for this test module; everything it launched is killed after."""
    previous = signal.signal(signal.SIGALRM, _on_alarm)
    signal.alarm(INTEGRATION_MODULE_TIMEOUT_S)
    master = RosMaster(sim_time=True).start()
    saved_uri = os.environ.get("ROS_MASTER_URI")
    os.environ["ROS_MASTER_URI"] = master.uri
    os.environ["ROS_IP"] = "127.0.0.1"
    os.environ["ROS_LOG_DIR"] = str(master.log_dir)
    try:
        yield master
    finally:
        master.stop()
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
        if saved_uri is None:
            os.environ.pop("ROS_MASTER_URI", None)
        else:
            os.environ["ROS_MASTER_URI"] = saved_uri


@pytest.fixture(scope="module")
def roslaunch(ros_master):
    """Factory: ``roslaunch("launch/sim.launch", world="default")`` against the module's master."""
    return ros_master.roslaunch


@pytest.fixture(scope="module")
def ros_node(ros_master):
    """Initialise rospy for the test process (once per process: one module per process)."""
    import rospy

    rospy.init_node("erazem_test", anonymous=True, disable_signals=True)
    yield rospy
    rospy.signal_shutdown("test module finished")
