"""The arm through ROS: named poses from config/arm_poses.yaml reach a wishing well
in front and a ring on the right, /sim/events reports both, the hook's contact
switch (/arm/hook_loaded) reads loaded from the pick to the drop, tf follows the joints,
and a bad trajectory does not kill the bridge. Runs with noise on and a depth
stamp offset, which must show in the stamps of the depth images.
rostest erazem_tests bridge_arm.test starts sim.launch for it.

The robot starts at (1.0, -1.55, 0) in tests/worlds/bridge_room.yaml: the green
well stands 0.35 m ahead, the green ring hangs 0.35 m to the right at 0.78 m.
"""

import json

import numpy as np
import pytest
import yaml

from support import REPO_ROOT, Nodes, wait_until

pytestmark = pytest.mark.integration

WORLD = REPO_ROOT / "tests/worlds/bridge_room.yaml"
POSES = yaml.safe_load((REPO_ROOT / "catkin_ws/src/pybullet_bridge/config/arm_poses.yaml").read_text())
START = np.array([1.0, -1.55])
WELL = np.array([1.35, -1.55, 0.45])
RING = np.array([1.0, -1.9, 0.78])
DEPTH_OFFSET = 0.05


@pytest.fixture(scope="module")
def arm(ros_node):
    launch = Nodes("/pybullet_bridge")
    rospy = ros_node
    import tf2_ros
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Bool, String
    from trajectory_msgs.msg import JointTrajectory

    events, joints, hook = [], [], []
    rospy.Subscriber("/sim/events", String, lambda m: events.append(json.loads(m.data)), queue_size=100)
    rospy.Subscriber("/joint_states", JointState, joints.append, queue_size=100)
    rospy.Subscriber("/arm/hook_loaded", Bool, lambda m: hook.append(m.data), queue_size=100)
    buffer = tf2_ros.Buffer()
    listener = tf2_ros.TransformListener(buffer)
    pub = rospy.Publisher("/arm_controller/command", JointTrajectory, queue_size=1)
    assert wait_until(lambda: rospy.get_time() > 0.5 and pub.get_num_connections() > 0, 60.0), (
        launch.log_tail()
    )
    # robot_state_publisher may start after the bridge, and sim time runs faster than the wall:
    # wait on the wall clock for the arm's links to join the bridge's odom tree
    assert wait_until(lambda: buffer.can_transform("odom", "arm_tip_link", rospy.Time(0)), 60.0), (
        f"no tf odom -> arm_tip_link:\n{launch.log_tail()}"
    )
    yield {
        "rospy": rospy,
        "pub": pub,
        "events": events,
        "joints": joints,
        "hook": hook,
        "tf": buffer,
        "listener": listener,
        "launch": launch,
    }
    assert launch.alive(), f"the bridge died:\n{launch.log_tail()}"


def move_to(arm, pose_name, seconds=2.0):
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    rospy = arm["rospy"]
    msg = JointTrajectory(joint_names=POSES["joint_names"])
    msg.points = [
        JointTrajectoryPoint(positions=POSES["poses"][pose_name], time_from_start=rospy.Duration(seconds))
    ]
    arm["pub"].publish(msg)
    end = rospy.get_time() + seconds + 0.5
    assert wait_until(lambda: rospy.get_time() >= end, 60.0)


def tip_in_map(arm):
    rospy = arm["rospy"]
    tf = arm["tf"].lookup_transform("odom", "arm_tip_link", rospy.Time(0), rospy.Duration(5.0))
    t = tf.transform.translation
    return np.array([t.x + START[0], t.y + START[1], t.z])  # odom = the start pose, yaw 0


def test_toss_coin_pose_is_over_the_well_and_fires_the_event(arm):
    move_to(arm, "toss_coin")
    assert arm["joints"][-1].position == pytest.approx(POSES["poses"]["toss_coin"], abs=1e-3)
    tip = tip_in_map(arm)
    assert np.hypot(*(tip[:2] - WELL[:2])) < 0.03
    assert tip[2] > WELL[2]
    tossed = [e for e in arm["events"] if e["event"] == "coin_tossed"]
    assert tossed and tossed[0]["colour"] == "green"


def test_depth_stamps_carry_the_offset(arm):
    from sensor_msgs.msg import Image

    rospy = arm["rospy"]
    rgb = rospy.wait_for_message("/camera/rgb/image_raw", Image, timeout=20.0)
    depth = rospy.wait_for_message("/camera/depth/image_raw", Image, timeout=20.0)
    offset = (depth.header.stamp - rgb.header.stamp).to_sec()
    frame_period = 0.1
    assert (offset - DEPTH_OFFSET) / frame_period == pytest.approx(
        round((offset - DEPTH_OFFSET) / frame_period), abs=1e-3
    )


def test_bad_trajectory_is_ignored(arm):
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    rospy = arm["rospy"]
    bad = JointTrajectory(joint_names=["elbow"], points=[JointTrajectoryPoint(positions=[1.0])])
    arm["pub"].publish(bad)
    end = rospy.get_time() + 0.5
    assert wait_until(lambda: rospy.get_time() >= end, 30.0)
    assert arm["launch"].alive()
    assert arm["joints"][-1].position == pytest.approx(POSES["poses"]["toss_coin"], abs=1e-3)


def test_reach_ring_pose_picks_the_ring_and_the_hook_switch_follows_it(arm):
    move_to(arm, "home")
    assert arm["hook"] and not any(arm["hook"]), "the hook read loaded before any pick"
    move_to(arm, "reach_ring_right")
    tip = tip_in_map(arm)
    assert np.linalg.norm(tip - RING) < 0.03
    picked = [e for e in arm["events"] if e["event"] == "ring_picked"]
    assert picked and picked[0]["colour"] == "green" and picked[0]["time"] > 0
    move_to(arm, "hold_ring", seconds=1.0)
    assert arm["hook"][-1] is True
    move_to(arm, "drop_ring")
    dropped = [e for e in arm["events"] if e["event"] == "ring_dropped"]
    assert dropped and dropped[0]["colour"] == "green"
    assert arm["hook"][-1] is False
