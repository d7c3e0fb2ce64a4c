"""The arm: named poses reach the well and the ring; trajectories are followed in time."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from pybullet_bridge.arm import JOINT_NAMES, ArmConfig, ArmController, tip_in_base

CONFIG_DIR = Path(__file__).resolve().parents[2] / "catkin_ws/src/pybullet_bridge/config"
BRIDGE = yaml.safe_load((CONFIG_DIR / "bridge.yaml").read_text())
ARM = ArmConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in BRIDGE["sim"]["arm"].items()})
POSES = yaml.safe_load((CONFIG_DIR / "arm_poses.yaml").read_text())
BASE_LINK_Z = BRIDGE["sim"]["frames"]["base_link_z_m"]


def tip_above_floor(name):
    tip = tip_in_base(ARM, np.array(POSES["poses"][name]))[:3, 3].copy()
    tip[2] += BASE_LINK_Z
    return tip


@pytest.mark.parametrize(
    "name, ahead", [("toss_coin_near", 0.30), ("toss_coin", 0.35), ("toss_coin_far", 0.40)]
)
def test_toss_poses_are_over_a_well_in_front(name, ahead):
    tip = tip_above_floor(name)
    assert tip[0] == pytest.approx(ahead, abs=0.005)
    assert abs(tip[1]) < 0.005
    assert 0.45 < tip[2] < 0.45 + 0.30


@pytest.mark.parametrize(
    "name, right",
    [("reach_ring_right_near", 0.30), ("reach_ring_right", 0.35), ("reach_ring_right_far", 0.40)],
)
def test_ring_poses_reach_beside_the_right_side(name, right):
    tip = tip_above_floor(name)
    assert tip[1] == pytest.approx(-right, abs=0.005)
    assert abs(tip[0]) < 0.01
    assert tip[2] == pytest.approx(0.79, abs=0.005)


def test_drop_pose_lowers_the_tip_below_the_release_height_beside_the_robot():
    tip = tip_above_floor("drop_ring")
    assert tip[1] == pytest.approx(-0.35, abs=0.005)
    assert tip[2] < BRIDGE["sim"]["events"]["ring_release_height_m"] - 0.05


def test_offer_pose_holds_the_ring_out_ahead_and_never_lets_it_go_on_the_way():
    events = BRIDGE["sim"]["events"]
    tip = tip_above_floor("offer_ring")
    assert tip == pytest.approx([0.40, 0.0, 0.55], abs=0.005)
    assert tip[0] - 0.0 >= events["offer_min_reach_m"] and tip[2] >= events["offer_min_height_m"]
    hold, offer = np.array(POSES["poses"]["hold_ring"]), np.array(POSES["poses"]["offer_ring"])
    for start, goal in ((hold, offer), (offer, hold)):
        heights = [
            tip_in_base(ARM, start + t * (goal - start))[2, 3] + BASE_LINK_Z for t in np.linspace(0, 1, 41)
        ]
        assert min(heights) > events["ring_release_height_m"] + 0.1, (
            "the joint-space path dips to the release height"
        )


def test_movement_knows_the_same_poses_as_the_simulated_arm():
    movement = yaml.safe_load((CONFIG_DIR.parents[1] / "movement/config/arm.yaml").read_text())
    assert movement["poses"] == POSES["poses"]


def test_joint_names_match():
    assert tuple(POSES["joint_names"]) == JOINT_NAMES


def test_trajectory_is_followed_over_time():
    arm = ArmController(ARM)
    arm.command(["arm_joint_2", "arm_joint_3"], [([0.5, 1.0], 1.0), ([0.0, 0.0], 2.0)], now=10.0)
    arm.step(10.5, 0.01)
    assert arm.positions[1:3] == pytest.approx([0.25, 0.5], abs=1e-6)
    arm.step(11.0, 0.01)
    assert arm.positions[1:3] == pytest.approx([0.5, 1.0], abs=1e-6)
    arm.step(12.5, 0.01)
    assert arm.positions == pytest.approx([0.0, 0.0, 0.0, 0.0])
    assert not arm.moving


def test_speed_limit_and_bad_commands():
    arm = ArmController(ARM)
    arm.command(["arm_joint_1"], [([3.0], 0.0)], now=0.0)
    arm.step(1.0, 0.01)
    assert arm.positions[0] == pytest.approx(ARM.max_joint_speed_rps * 1.0, abs=1e-6)
    with pytest.raises(ValueError, match="unknown arm joint"):
        arm.command(["elbow"], [([1.0], 1.0)], now=0.0)
    with pytest.raises(ValueError, match="no points"):
        arm.command(["arm_joint_1"], [], now=0.0)
