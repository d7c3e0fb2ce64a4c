"""Every detector's ObjectDetection is filled by erazem_ros.detections.detection_msg."""

import math

import pytest
from sensor_msgs.msg import Image

from erazem_geometry.messages import pose2d_from_pose
from erazem_ros.detections import detection_msg


def test_a_face_detection_carries_its_poses_label_and_crop():
    crop = Image(width=4, height=3)
    msg = detection_msg(
        12.5,
        "map",
        "face-x-1",
        "face",
        (1.0, 2.0, 0.3),
        math.pi / 2,
        (0.5, 2.0, 0.0),
        face_label="anna",
        image=crop,
    )
    assert (msg.header.stamp, msg.header.frame_id, msg.id, msg.type) == (12.5, "map", "face-x-1", "face")
    assert (msg.object_pose.position.x, msg.object_pose.position.y, msg.object_pose.position.z) == (
        1.0,
        2.0,
        0.3,
    )
    assert pose2d_from_pose(msg.object_pose)[2] == pytest.approx(math.pi / 2)
    assert pose2d_from_pose(msg.approaching_point_pose) == pytest.approx((0.5, 2.0, 0.0))
    assert msg.approaching_point_pose.position.z == 0.0
    assert (msg.face_label, msg.color, msg.detection_count) == ("anna", "", 1)
    assert msg.image.width == 4


def test_a_robustified_object_counts_its_members_and_keeps_its_colour():
    msg = detection_msg(
        0.0, "map", "ring-3", "ring", (0, 0, 1), 0.0, (1, 1, -1.0), colour="red", detection_count=7
    )
    assert (msg.color, msg.detection_count) == ("red", 7)
    assert pose2d_from_pose(msg.approaching_point_pose) == pytest.approx((1.0, 1.0, -1.0))


def test_without_an_approach_point_the_approach_pose_stays_empty():
    msg = detection_msg(0.0, "map", "c", "cylinder", (0, 0, 0))
    assert msg.approaching_point_pose.orientation.w == 0.0
