"""Ring and cylinder detector nodes on the default world with noise on.

The simulator runs at up to twice real time; this test publishes the static map and
a perfect map -> odom (from /sim/ground_truth, so localisation errors stay out
of it) and drives the robot with /cmd_vel through viewing stations chosen on
the map, turning to face each ring and well there. Every raw detection is
compared with the world file: position, colour, approach point (free, with
room for the robot, on the side the object faces). rostest erazem_tests
objects_detectors.test starts sim.launch and both detectors.
"""

from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest

from erazem_geometry.transforms import (
    matrix_from_pose2d,
    pose2d_from_matrix,
    quaternion_from_matrix,
    yaw_from_quaternion,
)
from erazem_world.loader import load_world
from erazem_world.maps import world_occupancy
from support import Nodes, wait_until

pytestmark = pytest.mark.integration

WORLD = load_world("default")
GRID = world_occupancy(WORLD)
ROBOT_RADIUS_M = 0.18
RING_TOLERANCE_M, CYLINDER_TOLERANCE_M = 0.10, 0.05
MATCH_DISTANCE_M = 0.35
DWELL_S = 2.0  # sim seconds spent facing each target
# The driver stands in for the localiser and future-dates map -> odom as it does, by more: this
# process handles the ground truth, the odometry and every detection, and lags the sim (which runs
# up to SIM_RTF times real time here) by more than the localiser does. map -> odom from ground
# truth only follows the odometry's slow drift, so a stamp ahead of it is harmless (amcl on the
# TurtleBot future-dates by 1 s).
TRANSFORM_TOLERANCE_S = 0.5
SIM_RTF = 2.0
CAMERA_RATE_HZ = 5.0  # half the Kinect rate: the sim renders half as much on the shared CPU
# (waypoint, targets to face there); targets are ("ring" | "cylinder", index in the world file).
# From (0.8, -0.4) the black well (4) stands 80 % behind the red one (2): it is faced from (1.6, -1.4).
STATIONS = [
    ((0.8, -0.4), [("cylinder", 2), ("cylinder", 3)]),
    ((1.6, -1.4), [("cylinder", 4), ("ring", 4)]),
    ((2.1, -0.8), [("ring", 2)]),
    ((1.0, 0.8), [("ring", 3)]),
    ((-0.2, 1.0), []),
    ((-0.9, 1.2), []),
    ((-1.0, 0.8), [("ring", 1), ("cylinder", 1)]),
    ((-1.7, 0.6), []),
    ((-1.7, -0.4), []),
    ((-0.9, -0.7), [("ring", 0), ("cylinder", 0)]),
]


RING_HALF_WIDTH_M = 0.1  # a ring seen edge-on is at most this wide either side of its centre
MIN_VISIBLE_FRACTION = 0.9


def visible_fraction(station: tuple[float, float], kind: str, index: int) -> float:
    """Share of the target's width, seen from the station, that no nearer well hides (top view)."""
    centre = target_xyz(kind, index)[:2] - np.asarray(station)
    distance = float(np.linalg.norm(centre))
    half_width = WORLD.cylinders[index].radius if kind == "cylinder" else RING_HALF_WIDTH_M
    bearing, half_angle = math.atan2(centre[1], centre[0]), math.asin(min(1.0, half_width / distance))
    rays = np.linspace(bearing - half_angle, bearing + half_angle, 201)
    clear = np.ones(rays.shape, dtype=bool)
    for other_index, well in enumerate(WORLD.cylinders):
        if kind == "cylinder" and other_index == index:
            continue
        offset = np.array([well.x, well.y]) - np.asarray(station)
        other_distance = float(np.linalg.norm(offset))
        if other_distance >= distance:
            continue
        other_bearing = math.atan2(offset[1], offset[0])
        other_half = math.asin(min(1.0, well.radius / other_distance))
        clear &= np.abs(np.arctan2(np.sin(rays - other_bearing), np.cos(rays - other_bearing))) > other_half
    return float(clear.mean())


def ring_normal(index: int) -> np.ndarray:
    """Unit vector (map xy) from the wall the ring's cube stands against towards the ring: its side."""
    ring = WORLD.rings[index]
    back = min(
        (w for w in WORLD.walls if w.distance_to(ring.x, ring.y) > 0.0),
        key=lambda w: w.distance_to(ring.x, ring.y),
    )
    normal = np.array([-math.sin(back.yaw), math.cos(back.yaw)])
    return normal if np.dot([ring.x - back.x, ring.y - back.y], normal) > 0 else -normal


def target_xyz(kind: str, index: int) -> np.ndarray:
    if kind == "ring":
        ring = WORLD.rings[index]
        return np.array([ring.x, ring.y, ring.z])
    cylinder = WORLD.cylinders[index]
    return np.array([cylinder.x, cylinder.y, cylinder.height / 2.0])


def map_message():
    from nav_msgs.msg import OccupancyGrid as GridMsg

    msg = GridMsg()
    msg.header.frame_id = "map"
    msg.info.resolution = GRID.resolution
    msg.info.width, msg.info.height = GRID.width, GRID.height
    msg.info.origin.position.x, msg.info.origin.position.y = GRID.origin_x, GRID.origin_y
    msg.info.origin.orientation.w = 1.0
    msg.data = GRID.data.ravel().tolist()
    return msg


def test_route_is_drivable_on_the_map():
    """The stations leave room for the robot and the straight legs between them are free."""
    for (a, _), (b, _) in zip(STATIONS, STATIONS[1:]):
        assert GRID.segment_is_free(*a, *b, radius=ROBOT_RADIUS_M + 0.02), f"leg {a} -> {b} hits a wall"
        for cylinder in WORLD.cylinders:
            p, q, c = np.array(a), np.array(b), np.array([cylinder.x, cylinder.y])
            t = np.clip(np.dot(c - p, q - p) / np.dot(q - p, q - p), 0.0, 1.0)
            assert np.linalg.norm(p + t * (q - p) - c) > cylinder.radius + ROBOT_RADIUS_M + 0.05


def test_every_faced_target_is_in_plain_view():
    """No nearer well hides a target from its station: a 2 s look at a sliver is no test of the detector."""
    for station, targets in STATIONS:
        for kind, index in targets:
            seen = visible_fraction(station, kind, index)
            assert seen >= MIN_VISIBLE_FRACTION, f"{kind} {index} from {station}: only {seen:.0%} in view"


class Driver:
    """Drives the robot with /cmd_vel from the true pose, and keeps map -> odom perfect."""

    def __init__(self, rospy):
        import message_filters
        import tf2_ros
        from geometry_msgs.msg import TransformStamped, Twist
        from nav_msgs.msg import Odometry

        self.rospy = rospy
        self.Twist = Twist
        self.TransformStamped = TransformStamped
        self.pose = None
        self.stamp = 0.0
        self.lock = threading.Lock()
        self.cmd = rospy.Publisher("/cmd_vel", Twist, queue_size=1)
        self.broadcaster = tf2_ros.TransformBroadcaster()
        self.sync = message_filters.TimeSynchronizer(
            [
                message_filters.Subscriber("/odom", Odometry),
                message_filters.Subscriber("/sim/ground_truth", Odometry),
            ],
            20,
        )
        self.sync.registerCallback(self.on_state)

    @staticmethod
    def _matrix(odometry) -> np.ndarray:
        p, q = odometry.pose.pose.position, odometry.pose.pose.orientation
        return matrix_from_pose2d(p.x, p.y, yaw_from_quaternion(q.x, q.y, q.z, q.w))

    def on_state(self, odom, truth) -> None:
        map_to_odom = self._matrix(truth) @ np.linalg.inv(self._matrix(odom))
        transform = self.TransformStamped()
        # future-dated (TRANSFORM_TOLERANCE_S): the detectors look the camera up at each frame's stamp
        transform.header.stamp = truth.header.stamp + self.rospy.Duration(TRANSFORM_TOLERANCE_S)
        transform.header.frame_id = "map"
        transform.child_frame_id = "odom"
        transform.transform.translation.x, transform.transform.translation.y = map_to_odom[:2, 3]
        q = quaternion_from_matrix(map_to_odom)
        r = transform.transform.rotation
        r.x, r.y, r.z, r.w = q
        self.broadcaster.sendTransform(transform)
        with self.lock:
            self.pose = pose2d_from_matrix(self._matrix(truth))
            self.stamp = truth.header.stamp.to_sec()

    def state(self):
        with self.lock:
            return self.pose, self.stamp

    def send(self, linear: float, angular: float) -> None:
        twist = self.Twist()
        twist.linear.x, twist.angular.z = linear, angular
        self.cmd.publish(twist)

    def _heading_error(self, x: float, y: float) -> tuple[float, float]:
        (px, py, yaw), _ = self.state()
        error = math.atan2(y - py, x - px) - yaw
        return math.atan2(math.sin(error), math.cos(error)), math.hypot(x - px, y - py)

    def face(self, x: float, y: float, timeout_s: float = 30.0) -> None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            error, _ = self._heading_error(x, y)
            if abs(error) < 0.03:
                break
            self.send(0.0, math.copysign(min(1.8, max(0.15, 2.5 * abs(error))), error))
            time.sleep(0.02)
        self.send(0.0, 0.0)

    def drive_to(self, x: float, y: float, timeout_s: float = 60.0) -> None:
        self.face(x, y)
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            error, distance = self._heading_error(x, y)
            if distance < 0.05:
                break
            if abs(error) > 0.4:
                self.face(x, y)
                continue
            self.send(min(0.45, 1.5 * distance), max(-1.5, min(1.5, 2.5 * error)))
            time.sleep(0.02)
        self.send(0.0, 0.0)

    def dwell(self, seconds: float, timeout_s: float = 30.0) -> tuple[float, float]:
        """Stand still for `seconds` of sim time; returns the (start, end) sim times."""
        _, start = self.state()
        deadline = time.monotonic() + timeout_s
        while self.state()[1] < start + seconds and time.monotonic() < deadline:
            self.send(0.0, 0.0)
            time.sleep(0.02)
        return start, self.state()[1]


@pytest.fixture(scope="module")
def drive_results(ros_node):
    """Drive the route past the launched sim and detectors; (detections by type, dwell windows, nodes)."""
    rospy = ros_node
    from nav_msgs.msg import OccupancyGrid as GridMsg

    from erazem_msgs.msg import ObjectDetection

    detections = {"ring": [], "cylinder": []}
    subs = [
        rospy.Subscriber(f"/{kind}_detections_raw", ObjectDetection, detections[kind].append, queue_size=100)
        for kind in detections
    ]
    map_pub = rospy.Publisher("/map", GridMsg, queue_size=1, latch=True)
    map_pub.publish(map_message())
    assert rospy.get_param("/pybullet_bridge/real_time_factor") == SIM_RTF
    assert rospy.get_param("/pybullet_bridge/camera_rate") == CAMERA_RATE_HZ
    sim = Nodes("/pybullet_bridge")
    driver = Driver(rospy)
    assert wait_until(lambda: driver.state()[0] is not None, 60.0), f"no ground truth:\n{sim.log_tail()}"
    rings, cylinders = Nodes("/ring_detector"), Nodes("/cylinder_detector")
    time.sleep(4.0)  # nodes load the colour model and the map
    for proc in (sim, rings, cylinders):
        assert proc.alive(), proc.log_tail()
    windows = []
    wall_start, (_, sim_start) = time.monotonic(), driver.state()
    for (x, y), targets in STATIONS:
        driver.drive_to(x, y)
        for kind, index in targets:
            goal = target_xyz(kind, index)
            driver.face(goal[0], goal[1])
            start, end = driver.dwell(DWELL_S)
            windows.append((kind, index, start, end))
    time.sleep(1.0)
    wall, simulated = time.monotonic() - wall_start, driver.state()[1] - sim_start
    print(f"route driven: {simulated:.1f} s sim in {wall:.1f} s wall")
    for proc in (rings, cylinders):
        assert proc.alive(), proc.log_tail()
    for sub in subs:
        sub.unregister()
    return detections, windows, rings, cylinders


def _match(kind: str, msg) -> tuple[int, float]:
    """(index of the nearest true object of that kind, horizontal distance to it)."""
    objects = WORLD.rings if kind == "ring" else WORLD.cylinders
    p = msg.object_pose.position
    distances = [math.hypot(p.x - o.x, p.y - o.y) for o in objects]
    return int(np.argmin(distances)), float(min(distances))


@pytest.mark.parametrize("kind", ["ring", "cylinder"])
def test_every_faced_object_is_detected_where_it_is(drive_results, kind):
    detections, windows, rings, cylinders = drive_results
    log = (rings if kind == "ring" else cylinders).log_tail()
    found = {}
    for msg in detections[kind]:
        index, distance = _match(kind, msg)
        if distance < MATCH_DISTANCE_M:
            found.setdefault(index, []).append(msg)
    for wkind, index, start, end in windows:
        if wkind != kind:
            continue
        in_window = [m for m in found.get(index, []) if start - 0.2 <= m.header.stamp.to_sec() <= end + 0.2]
        counts = {i: len(m) for i, m in sorted(found.items())}
        assert in_window, (
            f"{kind} {index} ({WORLD.rings[index].colour if kind == 'ring' else WORLD.cylinders[index].colour}) faced for {end - start:.1f} s but never detected; detections per object {counts}\n{log}"
        )


@pytest.mark.parametrize("kind", ["ring", "cylinder"])
def test_positions_colours_and_approach_points(drive_results, kind):
    detections, _, _, _ = drive_results
    tolerance = RING_TOLERANCE_M if kind == "ring" else CYLINDER_TOLERANCE_M
    objects = WORLD.rings if kind == "ring" else WORLD.cylinders
    assert detections[kind], f"no {kind} detections at all"
    errors, colours_right, colours_unknown, false_positives = [], 0, 0, 0
    for msg in detections[kind]:
        index, distance = _match(kind, msg)
        if distance >= MATCH_DISTANCE_M:
            false_positives += 1
            continue
        truth = target_xyz(kind, index)
        p = msg.object_pose.position
        errors.append(
            math.hypot(p.x - truth[0], p.y - truth[1])
            if kind == "cylinder"
            else float(np.linalg.norm([p.x - truth[0], p.y - truth[1], p.z - truth[2]]))
        )
        colours_right += msg.color == objects[index].colour
        colours_unknown += msg.color == "unknown"  # the camera turned too fast to find the ring in RGB
        a = msg.approaching_point_pose.position
        assert GRID.is_free(a.x, a.y) and GRID.has_room(a.x, a.y, ROBOT_RADIUS_M), (
            f"{msg.id}: approach point ({a.x:.2f}, {a.y:.2f}) has no room for the robot"
        )
        q = msg.approaching_point_pose.orientation
        yaw = yaw_from_quaternion(q.x, q.y, q.z, q.w)
        towards = math.atan2(truth[1] - a.y, truth[0] - a.x)
        assert abs(math.atan2(math.sin(yaw - towards), math.cos(yaw - towards))) < math.radians(25), (
            f"{msg.id}: approach yaw does not face the {kind}"
        )
        offset = np.array([a.x - truth[0], a.y - truth[1]])
        if kind == "ring":
            assert offset @ ring_normal(index) > 0.3, (
                f"{msg.id}: approach point on the wrong side of the ring"
            )
        else:
            assert 0.4 < np.linalg.norm(offset) < 1.1, (
                f"{msg.id}: approach point {np.linalg.norm(offset):.2f} m away"
            )
            for other in WORLD.cylinders:
                assert math.hypot(a.x - other.x, a.y - other.y) > other.radius + ROBOT_RADIUS_M
    errors = np.array(errors)
    n = len(errors)
    print(
        f"{kind}: {n} detections, error median {np.median(errors):.3f} max {errors.max():.3f} m, "
        f"colours {colours_right}/{n} ({colours_unknown} unknown), false {false_positives}"
    )
    assert false_positives <= max(1, 0.05 * len(detections[kind])), (
        f"{false_positives} false {kind} detections"
    )
    assert np.mean(errors <= tolerance) >= 0.9, f"{kind} errors: {np.round(np.sort(errors)[-10:], 3)}"
    assert errors.max() <= 2.0 * tolerance
    named = n - colours_unknown
    assert colours_right >= 0.9 * named, f"{kind} colours right in only {colours_right}/{named} named"
    assert named >= 0.6 * n, f"{kind}: {colours_unknown} of {n} colours unknown"


def test_bad_images_and_clouds_do_not_stop_the_detectors(drive_results, ros_node):
    """A wrong depth encoding, empty, all-NaN and z-less clouds: a warning each, no crash, detections go on."""
    rospy = ros_node
    from sensor_msgs.msg import CameraInfo, Image, PointCloud2, PointField

    from erazem_msgs.msg import ObjectDetection

    _, _, rings, cylinders = drive_results
    frames = []
    rospy.Subscriber("/camera/rgb/image_raw", Image, lambda m: frames.append(m.header.stamp), queue_size=1)
    after = []
    rospy.Subscriber("/cylinder_detections_raw", ObjectDetection, after.append, queue_size=50)
    publishers = {
        "rgb": rospy.Publisher("/camera/rgb/image_raw", Image, queue_size=10),
        "depth": rospy.Publisher("/camera/depth/image_raw", Image, queue_size=10),
        "info": rospy.Publisher("/camera/depth/camera_info", CameraInfo, queue_size=10),
        "cloud": rospy.Publisher("/camera/depth/points", PointCloud2, queue_size=10),
    }
    assert wait_until(lambda: frames, 20.0), "no camera frames"
    time.sleep(1.0)
    xyz = [
        PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1) for i, n in enumerate("xyz")
    ]
    nan_points = np.full((100, 3), np.nan, dtype=np.float32)
    for _ in range(3):
        # between two Kinect frames, so that the synchroniser pairs exactly these three
        stamp = frames[-1] + rospy.Duration(0.5 / CAMERA_RATE_HZ)
        rgb = Image(encoding="rgb8", height=480, width=640, step=1920, data=bytes(480 * 1920))
        # mono16 is no depth encoding (16UC1 millimetres and 32FC1 metres are, REP 118)
        depth = Image(encoding="mono16", height=480, width=640, step=1280, data=bytes(480 * 1280))
        info = CameraInfo(width=640, height=480, K=[554.26, 0, 319.5, 0, 554.26, 239.5, 0, 0, 1])
        for name, msg in (("rgb", rgb), ("depth", depth), ("info", info)):
            msg.header.stamp, msg.header.frame_id = stamp, "camera_depth_optical_frame"
            publishers[name].publish(msg)
        for fields, data, n in ((xyz, b"", 0), (xyz, nan_points.tobytes(), 100), (xyz[:2], bytes(800), 100)):
            cloud = PointCloud2(height=1, width=n, fields=fields, point_step=12, row_step=12 * n, data=data)
            cloud.header.stamp, cloud.header.frame_id = stamp, "camera_depth_optical_frame"
            publishers["cloud"].publish(cloud)
            time.sleep(0.4)  # the node keeps only the newest cloud while it works
    after.clear()
    assert wait_until(lambda: len(after) >= 2, 30.0), "no cylinder detections after the bad clouds"
    assert rings.alive(), rings.log_tail()
    assert cylinders.alive(), cylinders.log_tail()
    assert "depth image has encoding 'mono16'" in rings.log_text(), rings.log_tail(40)
    log = cylinders.log_text()
    assert "empty or all-NaN cloud skipped" in log or "has no 'z' field" in log, cylinders.log_tail(40)
