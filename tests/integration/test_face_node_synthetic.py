"""The face detector node on hand-made messages (no simulator): approximate
synchronisation, tf to map, the latched map, and bad messages in between that
must be skipped with a warning while the node keeps detecting. rostest erazem_tests
face_node_synthetic.test starts face_detector.launch (approximate sync) in sim time;
this test is the clock, the camera, tf and the map."""

from __future__ import annotations

import math

import pytest
from unit.test_faces_detector_pipeline import KINECT, OPTICAL_IN_MAP, synthetic_frame, wall_grid

from support import Nodes, wait_until

pytestmark = pytest.mark.integration

DISTANCE_M = 1.4


def messages(rospy, stamp: float):
    """rgb, depth and camera_info of the synthetic frame, all stamped `stamp`."""
    from cv_bridge import CvBridge
    from sensor_msgs.msg import CameraInfo

    bridge = CvBridge()
    rgb, depth = synthetic_frame(DISTANCE_M, 0.0, seed=13)
    t = rospy.Time.from_sec(stamp)
    rgb_msg = bridge.cv2_to_imgmsg(rgb, encoding="rgb8")
    depth_msg = bridge.cv2_to_imgmsg(depth, encoding="32FC1")
    info = CameraInfo(width=KINECT.width, height=KINECT.height, distortion_model="plumb_bob")
    info.K = KINECT.K.ravel().tolist()
    info.P = KINECT.P.ravel().tolist()
    for msg, frame in (
        (rgb_msg, "camera_rgb_optical_frame"),
        (depth_msg, "camera_depth_optical_frame"),
        (info, "camera_rgb_optical_frame"),
    ):
        msg.header.stamp, msg.header.frame_id = t, frame
    return rgb_msg, depth_msg, info


def map_msg(rospy):
    from nav_msgs.msg import OccupancyGrid

    grid = wall_grid(DISTANCE_M)
    msg = OccupancyGrid()
    msg.header.frame_id = "map"
    msg.info.resolution = grid.resolution
    msg.info.width, msg.info.height = grid.width, grid.height
    msg.info.origin.position.x, msg.info.origin.position.y = grid.origin_x, grid.origin_y
    msg.info.origin.orientation.w = 1.0
    msg.data = grid.data.ravel().tolist()
    return msg


def test_node_detects_on_synthetic_frames_and_survives_bad_ones(ros_node):
    import tf2_ros
    from geometry_msgs.msg import TransformStamped
    from nav_msgs.msg import OccupancyGrid
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import CameraInfo, Image

    from erazem_geometry.transforms import quaternion_from_matrix
    from erazem_msgs.msg import ObjectDetection

    rospy = ros_node
    clock = rospy.Publisher("/clock", Clock, queue_size=1)
    clock.publish(Clock(clock=rospy.Time.from_sec(1.0)))
    static = tf2_ros.StaticTransformBroadcaster()
    t = TransformStamped()
    t.header.frame_id, t.child_frame_id = "map", "camera_rgb_optical_frame"
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = OPTICAL_IN_MAP[:3, 3]
    qx, qy, qz, qw = quaternion_from_matrix(OPTICAL_IN_MAP)
    t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w = (
        qx,
        qy,
        qz,
        qw,
    )
    static.sendTransform(t)
    map_pub = rospy.Publisher("/map", OccupancyGrid, queue_size=1, latch=True)
    map_pub.publish(map_msg(rospy))
    rgb_pub = rospy.Publisher("/camera/rgb/image_raw", Image, queue_size=5)
    depth_pub = rospy.Publisher("/camera/depth/image_raw", Image, queue_size=5)
    info_pub = rospy.Publisher("/camera/rgb/camera_info", CameraInfo, queue_size=5)
    detections = []
    rospy.Subscriber("/face_detections_raw", ObjectDetection, detections.append, queue_size=50)

    node = Nodes("/face_detector")
    assert wait_until(lambda: "recogniser (the gallery views of world" in node.log_text(), 200.0), (
        node.log_tail()
    )
    assert wait_until(lambda: rgb_pub.get_num_connections() and info_pub.get_num_connections(), 30.0)

    def send(stamp: float, spoil: str = "") -> None:
        clock.publish(Clock(clock=rospy.Time.from_sec(stamp)))
        rgb, depth, info = messages(rospy, stamp)
        if spoil == "camera_info":
            info.K = [0.0] * 9
        elif spoil == "rgb":
            rgb.data = rgb.data[: len(rgb.data) // 2]
        elif spoil == "depth_encoding":
            depth.encoding = "rgb8"
        rgb_pub.publish(rgb)
        depth_pub.publish(depth)
        info_pub.publish(info)

    good = 0
    stamp = 2.0
    for spoil in ("", "", "camera_info", "", "rgb", "", "depth_encoding", ""):
        send(stamp, spoil)
        good += spoil == ""
        wanted = good
        wait_until(lambda wanted=wanted: len(detections) >= wanted, 15.0)
        stamp += 1.0  # the camera stands still: the view gate processes one frame per max_period (1 s)
    assert node.alive(), node.log_tail()
    assert len(detections) == good, f"{len(detections)} detections of {good} good frames\n{node.log_tail()}"
    log = node.log_text()
    assert "invalid K matrix" in log and "skipped" in log, log
    for msg in detections:
        p = msg.object_pose.position
        assert (p.x, p.y, p.z) == pytest.approx((DISTANCE_M, 0.0, 0.35), abs=0.04)
        a = msg.approaching_point_pose.position
        assert (a.x, a.y) == pytest.approx((DISTANCE_M + 0.02 - 0.6, p.y), abs=0.05)
        assert msg.header.frame_id == "map" and msg.type == "face" and msg.detection_count == 1
        q = msg.approaching_point_pose.orientation
        assert math.atan2(2 * q.w * q.z, 1 - 2 * q.z * q.z) == pytest.approx(0.0, abs=0.05)
        assert msg.image.encoding == "rgb8" and msg.image.width > 40
    assert len({msg.id for msg in detections}) == len(detections), "ids must be unique per detection"
