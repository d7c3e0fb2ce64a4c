"""Sensor faults through ROS (rostest erazem_tests bridge_faults.test): with 30 % of Kinect frames
lost the images arrive at about 7 of 10 Hz, on the camera's own 0.1 s grid, and scan and cloud miss
the same frames; with depth noise x3 a still pixel's spread over frames is three times the
calibrated sigma at its depth. The bridge says in its log what is switched on."""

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
