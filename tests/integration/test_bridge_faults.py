"""Sensor faults through ROS (rostest erazem_tests bridge_faults.test): with 30 % of Kinect frames
lost the images arrive at about 7 of 10 Hz, on the camera's own 0.1 s grid, and scan and cloud miss
the same frames; with depth noise x3 a still pixel's spread over frames is three times the
calibrated sigma at its depth. The bridge says in its log what is switched on. The world changes
that tests and benchmarks ask for (/sim/teleport_robot, /sim/place_object) happen and are refused
with their reason."""

import numpy as np
import pytest
import yaml

from support import REPO_ROOT, Nodes, wait_until

pytestmark = pytest.mark.integration

BRIDGE_CONFIG = REPO_ROOT / "catkin_ws/src/pybullet_bridge/config/bridge.yaml"
DROP, NOISE_SCALE, CAMERA_PERIOD_S = 0.3, 3.0, 0.1
SIM_SECONDS = 20.0


@pytest.fixture(scope="module")
def recording(ros_node):
    rospy = ros_node
    from sensor_msgs.msg import Image, LaserScan

    bridge = Nodes("/pybullet_bridge")
    assert wait_until(lambda: rospy.get_time() > 1.0, 60.0) and bridge.alive(), bridge.log_tail()
    assert rospy.get_param("/pybullet_bridge/frame_drop_probability") == DROP
    assert rospy.get_param("/pybullet_bridge/depth_noise_scale") == NOISE_SCALE
    images, depths, scans = [], [], []
    subs = [
        rospy.Subscriber("/camera/rgb/image_raw", Image, images.append, queue_size=500, buff_size=2**26),
        rospy.Subscriber("/camera/depth/image_raw", Image, depths.append, queue_size=500, buff_size=2**26),
        rospy.Subscriber("/scan", LaserScan, scans.append, queue_size=500),
    ]
    start = rospy.get_time()
    assert wait_until(lambda: rospy.get_time() > start + SIM_SECONDS, 90.0), "sim time stalled"
    for sub in subs:
        sub.unregister()
    return bridge, images, depths, scans


def test_the_bridge_logs_the_switched_on_faults(recording):
    bridge = recording[0]
    assert "faults: depth noise x3, 30 % of Kinect frames dropped" in bridge.log_text(), bridge.log_tail()
    assert bridge.alive()


def test_lost_frames_thin_the_camera_to_its_kept_share_on_the_camera_grid(recording):
    _, images, depths, scans = recording
    stamps = np.array([m.header.stamp.to_sec() for m in images])
    periods = np.diff(stamps) / CAMERA_PERIOD_S
    kept = len(stamps) / ((stamps[-1] - stamps[0]) / CAMERA_PERIOD_S + 1)
    assert 1.0 - DROP - 0.12 < kept < 1.0 - DROP + 0.12, f"{kept:.2f} of frames kept"
    np.testing.assert_allclose(periods, np.round(periods), atol=0.05)
    assert periods.max() >= 2, "no frame was lost"
    streams = [
        {round(s, 3) for s in stamps},
        {round(m.header.stamp.to_sec(), 3) for m in depths},
        {round(m.header.stamp.to_sec(), 3) for m in scans},
    ]
    first, last = max(min(s) for s in streams), min(max(s) for s in streams)  # the subscriptions began apart
    image_stamps, depth_stamps, scan_stamps = ({t for t in s if first <= t <= last} for s in streams)
    assert len(image_stamps) > 50
    assert image_stamps == depth_stamps == scan_stamps, "images, depth and scan must lose the same frames"


def test_depth_noise_is_scaled(recording):
    from cv_bridge import CvBridge

    from pybullet_bridge.kinect import depth_noise_sigma
    from pybullet_bridge.simulator import SimConfig

    depths = [CvBridge().imgmsg_to_cv2(m, "32FC1") for m in recording[2]]
    h, w = depths[0].shape
    patch = np.stack([d[h // 2 - 3 : h // 2 + 3, w // 2 - 3 : w // 2 + 3] for d in depths])
    assert np.isfinite(patch).all(), "the wall ahead must give depth at the image centre"
    measured = float(np.median(patch.std(axis=0)))
    calibrated_kinect = SimConfig.from_dict(yaml.safe_load(BRIDGE_CONFIG.read_text())["sim"]).kinect
    calibrated = float(depth_noise_sigma(np.array(float(np.median(patch))), calibrated_kinect))
    ratio = measured / calibrated
    assert 0.75 * NOISE_SCALE < ratio < 1.25 * NOISE_SCALE, (
        f"spread {measured * 1000:.1f} mm is {ratio:.2f} x the calibrated sigma"
    )


def test_world_changes_on_request_kidnap_the_robot_and_drop_a_cube_in_its_view(recording):
    """/sim/teleport_robot moves the true pose and not odometry; /sim/place_object drops a cube
    the scan sees; a refused change says why; each change is an event on /sim/events."""
    import json

    import rospy
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import LaserScan
    from std_msgs.msg import String

    from erazem_msgs.srv import SimPlaceObject, SimTeleport

    bridge = recording[0]
    events: list[dict] = []
    events_sub = rospy.Subscriber("/sim/events", String, lambda m: events.append(json.loads(m.data)))
    rospy.wait_for_service("/sim/teleport_robot", 10.0)
    teleport = rospy.ServiceProxy("/sim/teleport_robot", SimTeleport)
    place = rospy.ServiceProxy("/sim/place_object", SimPlaceObject)
    odom_before = rospy.wait_for_message("/odom", Odometry, 10.0).pose.pose.position

    refused = teleport(1.9, 0.0, 0.0)
    assert not refused.success and "overlap wall:0" in refused.message, refused
    reply = teleport(-1.0, 0.5, 0.0)
    assert reply.success, reply.message
    start = rospy.get_time()
    assert wait_until(lambda: rospy.get_time() > start + 1.0, 30.0)
    truth = rospy.wait_for_message("/sim/ground_truth", Odometry, 10.0).pose.pose.position
    assert (truth.x, truth.y) == pytest.approx((-1.0, 0.5), abs=0.01)
    odom = rospy.wait_for_message("/odom", Odometry, 10.0).pose.pose.position
    assert (odom.x, odom.y) == pytest.approx((odom_before.x, odom_before.y), abs=0.01), "odometry noticed"

    refused = place("cylinder:red", 0.0, 0.5)
    assert not refused.success and "no 'red' cylinder" in refused.message, refused
    assert place("cube", 0.0, 0.5).success
    start = rospy.get_time()
    assert wait_until(lambda: rospy.get_time() > start + 0.5, 30.0)
    scan = rospy.wait_for_message("/scan", LaserScan, 10.0)
    ahead = np.array(scan.ranges)[len(scan.ranges) // 2 - 3 : len(scan.ranges) // 2 + 4]
    # the cube's face is 0.85 m ahead of the base centre; the Kinect sits a few cm forward
    assert 0.65 < float(np.median(ahead)) < 0.9, ahead
    assert wait_until(lambda: len(events) >= 2, 10.0)
    events_sub.unregister()
    assert [e["event"] for e in events if e["event"] != "collision"][:2] == ["teleported", "object_placed"]
    assert "refused /sim/teleport_robot: the robot at (1.90, 0.00) would overlap wall:0" in bridge.log_text()
    assert bridge.alive()
