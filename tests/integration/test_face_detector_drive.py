"""The face detector on the simulator: the robot is driven (cmd_vel, noise on)
through all four rooms of the default world past its seven faces; every face it saw
frontally within 2.5 m must be detected, each single detection localised
within 15 cm, its approach point on the face's side of the wall and 0.6 m
(+-10 cm) out, and the faces recognised.

map -> odom comes from the ground truth here (a perfect localiser), so the
numbers measure the face detector, not the localiser. rostest erazem_tests
face_detector_drive.test starts sim.launch at START and face_detector.launch.
"""

from __future__ import annotations

import math
import threading
import time
from collections import Counter, deque

import numpy as np
import pytest

from support import Nodes, wait_until

pytestmark = pytest.mark.integration

START = (-1.6, -1.7, 2.78)
# (x, y, yaw) stops of the drive: the robot drives straight to each, then turns to the yaw and
# sweeps a little either side; yaw None = a waypoint to pass (around the wells, through doors)
ROUTE = [
    (-1.6, -1.7, 2.78),  # room A: woman_5 on the west wall, 21 deg off her normal
    (-1.6, -1.7, -1.84),  # woman_6 on the south wall
    (-2.1, -1.0, None),  # around the yellow well
    (-1.7, 0.0, None),  # the door A -> B
    (-1.8, 1.3, math.pi / 2),  # room B: woman_3 on the north wall
    (-1.2, 1.0, None),  # around the blue well
    (-0.5, 1.2, None),  # the door B -> C
    (0.0, 0.6, None),  # below the obstacle cube
    (1.0, 0.9, 0.62),  # room C: woman_2 on the diagonal wall, north-east
    (1.2, -0.2, math.pi),  # woman_4 on the x = -0.5 wall, to the west
    (1.7, -1.0, 0.0),  # Gargamel ahead (east wall)
    (1.7, -1.0, -2.03),  # woman_1 (south wall), seen about 26 deg off her normal
]
FRONTAL_DEG = 30.0  # "seen frontally": camera within this angle of the face normal
SEEN_RANGE_M = 2.5
MIN_FRAMES_SEEN = 3  # frames a face must be frontally in view to count as seen
CAMERA_FORWARD_M = 0.1  # camera_link ahead of base_footprint (bridge.yaml frames.camera_xyz)


class GroundTruthLocaliser:
    """Broadcasts map -> odom from /sim/ground_truth and /odom of the same stamp."""

    def __init__(self, rospy):
        import tf2_ros
        from geometry_msgs.msg import TransformStamped
        from nav_msgs.msg import Odometry

        self.rospy = rospy
        self.tf = tf2_ros.TransformBroadcaster()
        self.Transform = TransformStamped
        self.odoms = deque(maxlen=60)
        self.truth = None
        self.lock = threading.Lock()
        rospy.Subscriber("/odom", Odometry, self.on_odom, queue_size=30)
        rospy.Subscriber("/sim/ground_truth", Odometry, self.on_truth, queue_size=30)

    @staticmethod
    def pose2d(msg):
        from erazem_geometry.transforms import yaw_from_quaternion

        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        return p.x, p.y, yaw_from_quaternion(q.x, q.y, q.z, q.w)

    def on_odom(self, msg) -> None:
        with self.lock:
            self.odoms.append((msg.header.stamp.to_sec(), self.pose2d(msg)))

    def on_truth(self, msg) -> None:
        from erazem_geometry.transforms import matrix_from_pose2d, pose2d_from_matrix, quaternion_from_yaw

        stamp = msg.header.stamp.to_sec()
        truth = self.pose2d(msg)
        with self.lock:
            self.truth = truth
            match = [pose for t, pose in self.odoms if abs(t - stamp) < 1e-3]
        if not match:
            return
        map_odom = matrix_from_pose2d(*truth) @ np.linalg.inv(matrix_from_pose2d(*match[-1]))
        x, y, yaw = pose2d_from_matrix(map_odom)
        t = self.Transform()
        t.header.stamp = msg.header.stamp
        t.header.frame_id, t.child_frame_id = "map", "odom"
        t.transform.translation.x, t.transform.translation.y = x, y
        qx, qy, qz, qw = quaternion_from_yaw(yaw)
        t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w = (
            qx,
            qy,
            qz,
            qw,
        )
        self.tf.sendTransform(t)


def drive(rospy, localiser: GroundTruthLocaliser, route, on_tick) -> None:
    """Turn to each stop's yaw and drive straight to the next stop, with proportional control on the truth."""
    from geometry_msgs.msg import Twist

    from erazem_geometry.transforms import normalize_angle

    pub = rospy.Publisher("/cmd_vel", Twist, queue_size=1)
    rate = rospy.Rate(20)

    def command(v: float, w: float) -> None:
        msg = Twist()
        msg.linear.x, msg.angular.z = v, w
        pub.publish(msg)
        on_tick()
        rate.sleep()

    def turn_to(yaw: float, speed: float) -> None:
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline:
            error = normalize_angle(yaw - localiser.truth[2])
            if abs(error) < math.radians(2.0):
                return
            command(0.0, float(np.clip(1.5 * error, -speed, speed)))

    for x, y, yaw in route:
        deadline = time.monotonic() + 90.0
        while time.monotonic() < deadline:
            px, py, pyaw = localiser.truth
            distance = math.hypot(x - px, y - py)
            if distance < 0.05:
                break
            heading = math.atan2(y - py, x - px)
            error = normalize_angle(heading - pyaw)
            if abs(error) > math.radians(20.0):
                turn_to(heading, 1.5)
                continue
            command(min(0.45, 0.8 * distance), float(np.clip(2.0 * error, -1.0, 1.0)))
        if yaw is None:
            continue
        # look at the face slowly: sweep a little either side of the stop's yaw, then face it
        for offset in (-0.2, 0.2, 0.0):
            turn_to(yaw + offset, 0.6)
        for _ in range(5):  # hold still for a quarter of a second of sim time
            command(0.0, 0.0)
    command(0.0, 0.0)


def test_faces_detected_localised_and_approached_while_driving(ros_node):
    from erazem_geometry.walls import sight_line_hit
    from erazem_msgs.msg import ObjectDetection
    from erazem_world.loader import load_world
    from erazem_world.maps import world_occupancy

    rospy = ros_node
    world = load_world("default")
    faces = {p.id: p for p in world.people}
    sim, detector = Nodes("/pybullet_bridge"), Nodes("/face_detector")
    localiser = GroundTruthLocaliser(rospy)
    detections = []
    sub = rospy.Subscriber("/face_detections_raw", ObjectDetection, detections.append, queue_size=100)
    assert wait_until(lambda: localiser.truth is not None, 90.0), f"no ground truth:\n{sim.log_tail()}"
    at = localiser.truth
    assert np.hypot(at[0] - START[0], at[1] - START[1]) < 0.05, (
        f"the .test file's start_pose is not {START}: {at}"
    )
    ready = wait_until(lambda: "recogniser (the gallery views of world" in detector.log_text(), 240.0)
    assert ready, f"face detector did not start:\n{detector.log_tail()}"
    assert detector.alive(), detector.log_tail()

    seen_frames = {pid: 0 for pid in faces}
    grid = world_occupancy(world)

    def in_sight(cam: np.ndarray, p) -> bool:
        """No wall (map) and no well between the camera and the face centre."""
        front = np.array([p.x + 0.1 * math.cos(p.yaw), p.y + 0.1 * math.sin(p.yaw)])
        if sight_line_hit(grid, tuple(cam), tuple(front)) is not None:
            return False
        for c in world.cylinders:
            t = np.clip(np.dot([c.x, c.y] - cam, front - cam) / np.dot(front - cam, front - cam), 0.0, 1.0)
            if np.linalg.norm(cam + t * (front - cam) - [c.x, c.y]) < c.radius:
                return False
        return True

    def on_tick() -> None:
        x, y, yaw = localiser.truth
        cam = np.array([x + CAMERA_FORWARD_M * math.cos(yaw), y + CAMERA_FORWARD_M * math.sin(yaw)])
        for pid, p in faces.items():
            to_cam = cam - np.array([p.x, p.y])
            distance = float(np.linalg.norm(to_cam))
            off_normal = math.degrees(
                math.acos(np.dot(to_cam / distance, [math.cos(p.yaw), math.sin(p.yaw)]))
            )
            bearing = math.degrees(
                abs(
                    math.atan2(
                        math.sin(math.atan2(-to_cam[1], -to_cam[0]) - yaw),
                        math.cos(math.atan2(-to_cam[1], -to_cam[0]) - yaw),
                    )
                )
            )
            frontal = distance <= SEEN_RANGE_M and off_normal <= FRONTAL_DEG and bearing <= 22.0
            if frontal and in_sight(cam, p):
                seen_frames[pid] += 1  # 20 Hz ticks: 2 ticks per camera frame

    started = time.monotonic()
    drive(rospy, localiser, ROUTE, on_tick)
    rospy.sleep(1.0)
    wall_s = time.monotonic() - started
    sub.unregister()
    assert detector.alive(), detector.log_tail()

    seen = sorted(pid for pid, n in seen_frames.items() if n >= 2 * MIN_FRAMES_SEEN)
    assert set(seen) == set(faces), f"the route did not show every face: {seen_frames}"
    per_face = {pid: [] for pid in faces}
    false_positives = 0
    for msg in detections:
        position = np.array(
            [msg.object_pose.position.x, msg.object_pose.position.y, msg.object_pose.position.z]
        )
        nearest = min(faces.values(), key=lambda p: np.linalg.norm(position - [p.x, p.y, p.z]))
        if np.linalg.norm(position - [nearest.x, nearest.y, nearest.z]) > 0.5:
            false_positives += 1
            continue
        per_face[nearest.id].append(msg)
    lines = [
        f"drive {wall_s:.0f} s wall, {len(detections)} detections, {false_positives} far from every face"
    ]
    for pid in seen:
        msgs = per_face[pid]
        p = faces[pid]
        normal = np.array([math.cos(p.yaw), math.sin(p.yaw)])
        errors = [
            float(
                np.linalg.norm(
                    [
                        m.object_pose.position.x - p.x,
                        m.object_pose.position.y - p.y,
                        m.object_pose.position.z - p.z,
                    ]
                )
            )
            for m in msgs
        ]
        out = [
            float(
                np.dot(
                    [m.approaching_point_pose.position.x - p.x, m.approaching_point_pose.position.y - p.y],
                    normal,
                )
            )
            for m in msgs
        ]
        labels = [m.face_label for m in msgs]
        lines.append(
            f"{pid}: {len(msgs)} detections, error median {np.median(errors) if errors else float('nan'):.3f} "
            f"max {max(errors, default=float('nan')):.3f} m, approach out {min(out, default=0):.2f}..{max(out, default=0):.2f} m, "
            f"labels {dict(Counter(labels))}"
        )
    report = "\n".join(lines)
    print(report)
    for pid in seen:
        msgs = per_face[pid]
        p = faces[pid]
        normal = np.array([math.cos(p.yaw), math.sin(p.yaw)])
        assert msgs, f"{pid} was seen frontally within {SEEN_RANGE_M} m but never detected\n{report}"
        for m in msgs:
            error = np.linalg.norm(
                [
                    m.object_pose.position.x - p.x,
                    m.object_pose.position.y - p.y,
                    m.object_pose.position.z - p.z,
                ]
            )
            assert error <= 0.15, f"{pid} localised {error:.3f} m off\n{report}"
            ap = np.array(
                [m.approaching_point_pose.position.x - p.x, m.approaching_point_pose.position.y - p.y]
            )
            out = float(np.dot(ap, normal))
            assert 0.5 <= out <= 0.7, f"{pid} approach point {out:.2f} m out along the normal\n{report}"
            assert abs(float(np.cross(normal, ap))) <= 0.2, f"{pid} approach point off to the side\n{report}"
            assert m.type == "face" and m.detection_count == 1 and m.image.encoding == "rgb8"
        # single detections may say "unknown" (far from every gallery view); they must not name someone else
        named = [m.face_label for m in msgs if m.face_label != "unknown"]
        assert named.count(pid) >= 0.5 * len(msgs), f"{pid} recognised too rarely: {named}\n{report}"
        assert named.count(pid) >= 0.95 * len(named), f"{pid} taken for someone else: {named}\n{report}"
    assert false_positives <= 0.05 * max(len(detections), 1), report
