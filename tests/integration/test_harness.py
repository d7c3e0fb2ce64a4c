"""The harness itself: a private master, a real ObjectDetection round trip
through ROS, and nothing left running afterwards."""

# harness-timeout: 120

import os
import time

import pytest

from harness import RosMaster, wait_until

pytestmark = pytest.mark.integration


def test_object_detection_round_trip(ros_node):
    from erazem_msgs.msg import ObjectDetection

    rospy = ros_node
    received = []
    sub = rospy.Subscriber("/test/detections", ObjectDetection, received.append)
    pub = rospy.Publisher("/test/detections", ObjectDetection, queue_size=1, latch=True)
    msg = ObjectDetection(id="face-7", color="red", face_label="gargamel", type="face")
    msg.object_pose.position.x = 1.25
    msg.approaching_point_pose.orientation.w = 1.0
    msg.detection_count = 3
    pub.publish(msg)
    assert wait_until(lambda: received, 10.0), "no ObjectDetection came back through the master"
    got = received[0]
    assert (got.id, got.color, got.face_label, got.type) == ("face-7", "red", "gargamel", "face")
    assert got.object_pose.position.x == pytest.approx(1.25)
    assert got.detection_count == 3
    assert rospy.get_param("/use_sim_time") is True
    sub.unregister()
    pub.unregister()


def test_master_is_private_and_stops_cleanly():
    master = RosMaster(sim_time=False).start()
    try:
        assert master.responds()
        assert master.uri != os.environ.get("ROS_MASTER_URI"), "second master must get its own port"
        pid = master.master_pid()
        assert pid > 0
    finally:
        master.stop()
    assert wait_until(lambda: not os.path.exists(f"/proc/{pid}"), 10.0), "rosmaster still running"
    assert not master.responds()
    time.sleep(0.2)
