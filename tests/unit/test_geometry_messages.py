"""ROS message conversions of erazem_geometry.messages: covariances and transforms."""

import numpy as np
import pytest


def test_planar_covariance_round_trips_through_a_ros_6x6():
    from erazem_geometry.messages import planar_covariance, ros_pose_covariance

    cov = np.array([[0.04, 0.01, 0.002], [0.01, 0.09, -0.003], [0.002, -0.003, 0.01]])
    flat = ros_pose_covariance(cov)
    assert len(flat) == 36 and flat[0] == 0.04 and flat[7] == 0.09 and flat[35] == 0.01
    assert flat[14] == 0.0 and flat[21] == 0.0, "z and roll stay zero"
    assert np.array_equal(planar_covariance(flat), cov)


def test_transform_msg_carries_a_planar_pose():
    from erazem_geometry.messages import transform_msg
    from erazem_geometry.transforms import matrix_from_pose2d, matrix_from_transform_msg, pose2d_from_matrix

    msg = transform_msg("map", "odom", matrix_from_pose2d(1.5, -0.25, 2.0), 7)
    assert (msg.header.frame_id, msg.child_frame_id, msg.header.stamp) == ("map", "odom", 7)
    assert pose2d_from_matrix(matrix_from_transform_msg(msg.transform)) == pytest.approx((1.5, -0.25, 2.0))


def test_a_planar_estimate_and_a_particle_cloud_keep_their_poses_and_covariance():
    from erazem_geometry.messages import (
        planar_covariance,
        planar_pose_array,
        planar_pose_with_covariance,
        pose2d_from_pose,
    )

    cov = np.diag([0.04, 0.09, 0.01])
    msg = planar_pose_with_covariance("map", 12.5, (1.0, -2.0, 0.5), cov)
    assert msg.header.frame_id == "map" and msg.header.stamp == 12.5
    assert pose2d_from_pose(msg.pose.pose) == pytest.approx((1.0, -2.0, 0.5))
    assert np.allclose(planar_covariance(msg.pose.covariance), cov)
    cloud = planar_pose_array("map", 12.5, [(0.0, 0.0, 0.0), (1.0, 2.0, -1.0)])
    assert [pose2d_from_pose(p) for p in cloud.poses] == [pytest.approx((0, 0, 0)), pytest.approx((1, 2, -1))]
