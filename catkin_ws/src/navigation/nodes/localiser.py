#!/usr/bin/env python3
"""localiser: amcl-like Monte Carlo localisation on /scan against its map (`map`, remapped to the
2.5 cm /localisation_map by navigation.launch).

Reads the odometry pose from tf (odom -> base_footprint at the scan stamp) and
the laser's mounting from tf (base_footprint -> the scan's frame), runs
navigation.localiser.Localiser, and publishes map -> odom (future-dated by
transform_tolerance, as amcl does), /amcl_pose and /particlecloud.
/initialpose (e.g. rviz's "2D Pose Estimate") re-initialises the filter.
"""

from __future__ import annotations

import threading

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import PoseArray, PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from sensor_msgs.msg import LaserScan

from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.messages import (
    planar_covariance,
    planar_pose_array,
    planar_pose_with_covariance,
    transform_msg,
)
from erazem_geometry.transforms import matrix_from_pose2d, yaw_from_quaternion
from erazem_ros.node import lookup_pose2d, private_params
from erazem_ros.params import load_configs
from navigation.cpu_meter import CpuMeter
from navigation.likelihood_field import LaserModelConfig, Scan
from navigation.localiser import (
    Localiser,
    LocaliserNodeConfig,
    UpdateConfig,
    checked_initial_pose,
    saved_pose_record,
)
from navigation.lost_detector import LostConfig
from navigation.particle_filter import FilterConfig


class LocaliserNode:
    def __init__(self) -> None:
        classes = (LocaliserNodeConfig, FilterConfig, LaserModelConfig, UpdateConfig, LostConfig)
        params = private_params("localiser", *classes, extra=("last_pose",))
        self.config, filter_config, laser, update, lost = load_configs(params, *classes)
        seed = self.config.seed if self.config.seed >= 0 else None
        self.localiser = Localiser(filter_config, laser, update, np.random.default_rng(seed), lost)
        self.lock = threading.Lock()
        self.update_cpu = CpuMeter()  # CPU per filter update, logged at shutdown (issue 17: vs amcl)
        rospy.on_shutdown(lambda: rospy.loginfo("localiser: %s", self.update_cpu.describe("updates")))
        self.laser_poses: dict[str, tuple[float, float, float]] = {}
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.tf_broadcaster = tf2_ros.TransformBroadcaster()
        self.pose_pub = rospy.Publisher("amcl_pose", PoseWithCovarianceStamped, queue_size=2, latch=True)
        self.cloud_pub = rospy.Publisher("particlecloud", PoseArray, queue_size=2)
        cfg = self.config
        self.run_id = str(rospy.get_param("/run_id", ""))
        resumed = self.localiser.start(cfg, rospy.get_param("~last_pose", None), self.run_id)
        if resumed is not None:  # respawned by roslaunch
            rospy.logwarn(resumed)
        rospy.Timer(rospy.Duration(cfg.save_pose_period), self.save_pose)
        rospy.Subscriber("map", OccupancyGridMsg, self.on_map, queue_size=1)
        rospy.Subscriber("initialpose", PoseWithCovarianceStamped, self.on_initial_pose, queue_size=1)
        rospy.Subscriber("scan", LaserScan, self.on_scan, queue_size=1, buff_size=2**20)
        start = (cfg.initial_pose_x, cfg.initial_pose_y, cfg.initial_pose_a)
        rospy.loginfo(
            "localiser: initial pose (%.2f, %.2f, %.2f), waiting for %s and /scan",
            *start,
            rospy.resolve_name("map"),
        )

    def on_map(self, msg: OccupancyGridMsg) -> None:
        try:
            grid = OccupancyGrid.from_msg(msg)
            with self.lock:
                self.localiser.set_map(grid)
            rospy.loginfo("localiser: map %d x %d at %.3f m", grid.width, grid.height, grid.resolution)
        except ValueError as error:
            rospy.logwarn("localiser: unusable map on %s: %s", rospy.resolve_name("map"), error)

    def on_initial_pose(self, msg: PoseWithCovarianceStamped) -> None:
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        try:
            pose, cov = checked_initial_pose(
                msg.header.frame_id,
                self.config.global_frame,
                (p.x, p.y, yaw_from_quaternion(q.x, q.y, q.z, q.w)),
                planar_covariance(msg.pose.covariance),
                self.config.initial_covariance(),
            )
            with self.lock:
                self.localiser.set_pose(pose, cov)
            rospy.loginfo("localiser: re-initialised at (%.2f, %.2f, %.2f)", *pose)
        except ValueError as error:
            rospy.logwarn("localiser: /initialpose ignored: %s", error)

    def save_pose(self, _event) -> None:
        """Keep map -> odom on the parameter server (~last_pose), for a respawned localiser."""
        with self.lock:
            map_to_odom = self.localiser.map_to_odom()
            if map_to_odom is None or self.localiser.cov_at_update is None:
                return
            record = saved_pose_record(map_to_odom, self.localiser.cov_at_update, self.run_id)
        rospy.set_param("~last_pose", record)

    def on_scan(self, msg: LaserScan) -> None:
        cfg = self.config
        try:
            frame = msg.header.frame_id
            if frame not in self.laser_poses:
                self.laser_poses[frame] = lookup_pose2d(self.tf_buffer, cfg.base_frame, frame, cfg.tf_timeout)
            odom = lookup_pose2d(
                self.tf_buffer, cfg.odom_frame, cfg.base_frame, cfg.tf_timeout, msg.header.stamp
            )
            ranges = np.asarray(msg.ranges, dtype=float)
            scan = Scan(ranges, msg.angle_min, msg.angle_increment, msg.range_min, msg.range_max)
            with self.lock:
                step = self.localiser.step(
                    odom, scan, self.laser_poses[frame], msg.header.stamp.to_sec(), self.update_cpu
                )
        except (
            tf2_ros.LookupException,
            tf2_ros.ConnectivityException,
            tf2_ros.ExtrapolationException,
        ) as error:
            rospy.logwarn_throttle(5.0, f"localiser: no transform for the scan: {error}")
            return
        except ValueError as error:
            rospy.logwarn_throttle(5.0, f"localiser: scan ignored: {error}")
            return
        for report in step.lost:
            rospy.logwarn(f"localiser: {report}")
        if step.map_to_odom is None:
            return
        try:
            self.publish_transform(step.map_to_odom, msg.header.stamp)
            if step.estimate is not None:
                self.publish_estimate(*step.estimate, msg.header.stamp)
        except rospy.ROSException:  # a scan that arrives while the node shuts down: nothing to tell
            if not rospy.is_shutdown():
                raise

    def publish_transform(self, map_to_odom, stamp) -> None:
        """map -> odom, future-dated by transform_tolerance as amcl does."""
        cfg = self.config
        future = stamp + rospy.Duration(cfg.transform_tolerance)
        matrix = matrix_from_pose2d(*map_to_odom)
        self.tf_broadcaster.sendTransform(transform_msg(cfg.global_frame, cfg.odom_frame, matrix, future))

    def publish_estimate(self, pose, cov, particles, stamp) -> None:
        frame = self.config.global_frame
        self.pose_pub.publish(planar_pose_with_covariance(frame, stamp, pose, cov))
        if self.cloud_pub.get_num_connections() > 0:
            self.cloud_pub.publish(planar_pose_array(frame, stamp, particles))


def main() -> None:
    rospy.init_node("localiser")
    try:
        LocaliserNode()
    except ValueError as error:
        rospy.logfatal("localiser: bad configuration: %s", error)
        raise SystemExit(1) from error
    rospy.spin()


if __name__ == "__main__":
    main()
