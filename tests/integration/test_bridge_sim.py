"""The simulator through ROS: every contract topic with its type, frame and sim-time rate,
the tf tree, metric depth, a detectable face, driving, people and collisions.

One sim.launch (noise off, Kinect at 320 x 240 to keep CI fast on 2 cores) on
tests/worlds/bridge_room.yaml (rostest erazem_tests bridge_sim.test); the tests
run in file order and the later ones move the robot.
"""

import json
import math
import time

import cv2
import numpy as np
import pytest
import yaml

from support import REPO_ROOT, Nodes, wait_until

pytestmark = pytest.mark.integration

WORLD = REPO_ROOT / "tests/worlds/bridge_room.yaml"
BRIDGE_CONFIG = REPO_ROOT / "catkin_ws/src/pybullet_bridge/config/bridge.yaml"
WIDTH, HEIGHT = 320, 240
WALL_FACE_X = 1.95  # inner face of the wall ahead of the start pose
ROBOT_RADIUS = 0.18


class Collector:
    """Keeps every message of a topic."""

    def __init__(self, rospy, topic, msg_type):
        self.messages = []
        self.subscriber = rospy.Subscriber(
            topic, msg_type, self.messages.append, queue_size=200, buff_size=2**26
        )

    def clear(self):
        self.messages.clear()

    def stamp_rate(self):
        stamps = [m.header.stamp.to_sec() for m in self.messages]
        return (len(stamps) - 1) / (stamps[-1] - stamps[0])


@pytest.fixture(scope="module")
def sim(ros_node):
    launch = Nodes("/pybullet_bridge", "/map_server")
    rospy = ros_node
    import tf2_ros
    from nav_msgs.msg import Odometry

    buffer = tf2_ros.Buffer()
    listener = tf2_ros.TransformListener(buffer)

    ok = wait_until(lambda: rospy.get_time() > 1.0, 60.0) and launch.alive()
    assert ok, f"no sim time from the bridge:\n{launch.log_tail()}"
    truth = Collector(rospy, "/sim/ground_truth", Odometry)
    from std_msgs.msg import String

    events = Collector(rospy, "/sim/events", String)
    heard = Collector(rospy, "/speech/heard", String)
    yield {
        "launch": launch,
        "rospy": rospy,
        "truth": truth,
        "events": events,
        "heard": heard,
        "tf": buffer,
        "tf_listener": listener,
    }
    assert launch.alive(), f"the bridge died:\n{launch.log_tail()}"


def wait_sim(rospy, seconds, timeout_s=60.0):
    end = rospy.get_time() + seconds
    assert wait_until(lambda: rospy.get_time() >= end, timeout_s), "sim time stopped"


def test_topics_types_frames_and_rates(sim):
    rospy = sim["rospy"]
    from nav_msgs.msg import OccupancyGrid, Odometry
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import CameraInfo, Image, JointState, LaserScan, PointCloud2

    expected = {
        "/camera/rgb/image_raw": (Image, "camera_rgb_optical_frame", 10.0),
        "/camera/rgb/camera_info": (CameraInfo, "camera_rgb_optical_frame", 10.0),
        "/camera/depth/image_raw": (Image, "camera_depth_optical_frame", 10.0),
        "/camera/depth/camera_info": (CameraInfo, "camera_depth_optical_frame", 10.0),
        "/camera/depth/points": (PointCloud2, "camera_depth_optical_frame", 10.0),
        "/scan": (LaserScan, "camera_depth_frame", 10.0),
        "/odom": (Odometry, "odom", 30.0),
        "/sim/ground_truth": (Odometry, "map", 30.0),
        "/joint_states": (JointState, "", 30.0),
    }
    collectors = {topic: Collector(rospy, topic, spec[0]) for topic, spec in expected.items()}
    clock = Collector(rospy, "/clock", Clock)
    maps = Collector(rospy, "/map", OccupancyGrid)
    wait_sim(rospy, 3.0)
    for topic, (_, frame, rate) in expected.items():
        msgs = collectors[topic].messages
        assert len(msgs) >= 5, f"{topic}: only {len(msgs)} messages in 3 s of sim time"
        assert msgs[-1].header.frame_id == frame, topic
        assert collectors[topic].stamp_rate() == pytest.approx(rate, rel=0.1), topic
    clock_times = [m.clock.to_sec() for m in clock.messages]
    # the test's own subscriber may drop some of them; the typical step between two shows the rate
    clock_rate = yaml.safe_load(BRIDGE_CONFIG.read_text())["clock_rate_hz"]
    assert np.median(np.diff(clock_times)) == pytest.approx(1.0 / clock_rate, rel=0.05)
    rgb, depth = (
        collectors["/camera/rgb/image_raw"].messages[-1],
        collectors["/camera/depth/image_raw"].messages[-1],
    )
    assert (rgb.encoding, rgb.width, rgb.height) == ("rgb8", WIDTH, HEIGHT)
    assert (depth.encoding, depth.width, depth.height) == ("32FC1", WIDTH, HEIGHT)
    odom = collectors["/odom"].messages[-1]
    assert odom.child_frame_id == "base_footprint"
    assert collectors["/sim/ground_truth"].messages[-1].child_frame_id == "base_footprint"
    info = collectors["/camera/rgb/camera_info"].messages[-1]
    focal = (WIDTH / 2) / math.tan(math.radians(30.0))
    assert info.K[0] == pytest.approx(focal, abs=0.05) and info.K[2] == pytest.approx((WIDTH - 1) / 2)
    cloud = collectors["/camera/depth/points"].messages[-1]
    assert [f.name for f in cloud.fields] == ["x", "y", "z", "rgb"] and cloud.width > 5000
    assert wait_until(lambda: maps.messages, 20.0), "no /map from map_server"
    assert maps.messages[0].info.resolution == pytest.approx(0.05)
    rgb_stamps = {m.header.stamp for m in collectors["/camera/rgb/image_raw"].messages}
    depth_stamps = {m.header.stamp for m in collectors["/camera/depth/image_raw"].messages}
    assert len(rgb_stamps & depth_stamps) >= 5, "rgb and depth of one render share a stamp"
    for collector in (*collectors.values(), clock, maps):
        collector.subscriber.unregister()


def test_tf_tree_reaches_optical_frames_and_arm_tip(sim):
    rospy, buffer = sim["rospy"], sim["tf"]
    for frame in ("camera_rgb_optical_frame", "camera_depth_optical_frame", "arm_tip_link"):
        tf = buffer.lookup_transform("odom", frame, rospy.Time(0), rospy.Duration(10.0))
        if frame.endswith("optical_frame"):
            assert tf.transform.translation.x == pytest.approx(0.10, abs=1e-3)
            assert tf.transform.translation.z == pytest.approx(0.35, abs=1e-3)
    optical = buffer.lookup_transform("base_link", "camera_depth_optical_frame", rospy.Time(0))
    q = optical.transform.rotation
    z_axis = np.array([2 * (q.x * q.z + q.w * q.y), 2 * (q.y * q.z - q.w * q.x), 1 - 2 * (q.x**2 + q.y**2)])
    assert z_axis == pytest.approx([1.0, 0.0, 0.0], abs=1e-6), "optical z looks forward"


def test_depth_of_the_wall_projects_onto_the_wall(sim):
    rospy, buffer = sim["rospy"], sim["tf"]
    from cv_bridge import CvBridge
    from sensor_msgs.msg import CameraInfo, Image

    from erazem_geometry.camera import PinholeCamera
    from erazem_geometry.transforms import matrix_from_transform_msg, transform_points

    depth_msg = rospy.wait_for_message("/camera/depth/image_raw", Image, timeout=20.0)
    info = rospy.wait_for_message("/camera/depth/camera_info", CameraInfo, timeout=20.0)
    tf = buffer.lookup_transform(
        "odom", depth_msg.header.frame_id, depth_msg.header.stamp, rospy.Duration(10.0)
    )
    depth = CvBridge().imgmsg_to_cv2(depth_msg)
    camera = PinholeCamera.from_camera_info(info)
    top = int(camera.cy - camera.fy * 0.25 / (WALL_FACE_X - 0.10)) + 3  # the wall's top edge (0.6 m) + margin
    rows, cols = np.mgrid[top : int(camera.cy) + 30 : 2, 10 : WIDTH - 10 : 2]
    z = depth[rows, cols]
    points = transform_points(
        matrix_from_transform_msg(tf.transform), camera.pixel_to_point(cols.ravel(), rows.ravel(), z.ravel())
    )
    points = points[np.isfinite(points).all(axis=1)]
    assert len(points) > 500
    # odom = map here: the robot starts at the map origin and has not moved.
    wall_points = points[np.abs(points[:, 1]) < 1.9]
    assert np.max(np.abs(wall_points[:, 0] - WALL_FACE_X)) < 0.03
    assert np.all((wall_points[:, 2] > 0.0) & (wall_points[:, 2] < 0.62))


def test_scan_sees_the_wall_ahead(sim):
    rospy = sim["rospy"]
    from sensor_msgs.msg import LaserScan

    scan = rospy.wait_for_message("/scan", LaserScan, timeout=20.0)
    ranges = np.array(scan.ranges)
    angles = scan.angle_min + scan.angle_increment * np.arange(len(ranges))
    assert scan.angle_max == pytest.approx(-scan.angle_min) and scan.angle_max == pytest.approx(
        math.radians(30), abs=0.01
    )
    expected = (WALL_FACE_X - 0.10) / np.cos(angles)  # the wall x = 1.95 seen from the camera at x = 0.10
    assert np.all(np.abs(ranges - expected) < 0.02)


def drive_for(rospy, linear, angular, sim_seconds):
    """Publish /cmd_vel for `sim_seconds` of sim time, then a stop."""
    from geometry_msgs.msg import Twist

    pub = rospy.Publisher("/cmd_vel", Twist, queue_size=1)
    assert wait_until(lambda: pub.get_num_connections() > 0, 10.0)
    cmd = Twist()
    cmd.linear.x, cmd.angular.z = linear, angular
    end = rospy.get_time() + sim_seconds
    while rospy.get_time() < end:
        pub.publish(cmd)
        time.sleep(0.01)
    pub.publish(Twist())
    wait_sim(rospy, 1.0)


def test_nobody_answers_from_afar(sim):
    from std_msgs.msg import String

    rospy = sim["rospy"]
    say = rospy.Publisher("/greeter/say", String, queue_size=1)
    assert wait_until(lambda: say.get_num_connections() > 0, 10.0)
    sim["heard"].clear()
    say.publish(String(data="Hello, what kind of women do you like?"))
    wait_sim(rospy, 2.0)
    assert sim["heard"].messages == [], "Gargamel is 1.94 m away"


def test_cmd_vel_drives_the_commanded_distance_and_odom_agrees(sim):
    rospy = sim["rospy"]
    from nav_msgs.msg import Odometry

    start_truth = sim["truth"].messages[-1].pose.pose.position
    start_odom = rospy.wait_for_message("/odom", Odometry, timeout=10.0).pose.pose.position
    drive_for(rospy, 0.25, 0.0, 4.0)
    end_truth = sim["truth"].messages[-1].pose.pose.position
    end_odom = rospy.wait_for_message("/odom", Odometry, timeout=10.0).pose.pose.position
    travelled = math.hypot(end_truth.x - start_truth.x, end_truth.y - start_truth.y)
    assert travelled == pytest.approx(1.0, rel=0.05)
    odom_travelled = math.hypot(end_odom.x - start_odom.x, end_odom.y - start_odom.y)
    assert odom_travelled == pytest.approx(travelled, rel=0.02)


def test_face_in_view_is_found_by_haar(sim):
    rospy = sim["rospy"]
    assert sim["truth"].messages[-1].pose.pose.position.x > 0.95, "0.85 m from the face now"
    from cv_bridge import CvBridge
    from sensor_msgs.msg import Image

    rgb = CvBridge().imgmsg_to_cv2(rospy.wait_for_message("/camera/rgb/image_raw", Image, timeout=20.0))
    cascade = cv2.CascadeClassifier(cv2.data.haarcascades + "haarcascade_frontalface_default.xml")
    faces = cascade.detectMultiScale(cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY), scaleFactor=1.1, minNeighbors=4)
    assert len(faces) >= 1
    x, y, w, h = faces[0]
    assert abs(x + w / 2 - WIDTH / 2) < 20 and abs(y + h / 2 - HEIGHT / 2) < 25, "the face straight ahead"


def test_person_answers_when_approached(sim):
    from std_msgs.msg import String

    rospy = sim["rospy"]
    assert sim["truth"].messages[-1].pose.pose.position.x > 0.95, "1 m from the face now"
    say = rospy.Publisher("/greeter/say", String, queue_size=1)
    assert wait_until(lambda: say.get_num_connections() > 0, 10.0)
    sim["heard"].clear()
    say.publish(String(data="What kind of women do you like?"))
    assert wait_until(lambda: sim["heard"].messages, 20.0), "no answer on /speech/heard"
    answer = sim["heard"].messages[0].data.lower()
    assert "short" in answer and "bright" in answer
    events = [json.loads(m.data) for m in sim["events"].messages]
    answered = [e for e in events if e["event"] == "answered"]
    assert answered and answered[-1]["who"] == "gargamel" and "time" in answered[-1]


def test_driving_into_the_wall_gives_a_collision_and_no_penetration(sim):
    rospy = sim["rospy"]
    drive_for(rospy, 0.4, 0.0, 4.0)
    x = sim["truth"].messages[-1].pose.pose.position.x
    assert x <= WALL_FACE_X - ROBOT_RADIUS + 1e-3
    assert x == pytest.approx(WALL_FACE_X - ROBOT_RADIUS, abs=0.01)
    events = [json.loads(m.data) for m in sim["events"].messages]
    collisions = [e for e in events if e["event"] == "collision"]
    assert collisions and collisions[0]["with"].startswith("wall")
