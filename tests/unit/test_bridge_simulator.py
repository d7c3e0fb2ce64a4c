"""The simulator without ROS: a picked ring travels with the arm tip and is drawn there."""

import numpy as np
import pybullet as pb
import pytest
import yaml

from erazem_world.loader import load_world
from pybullet_bridge.drive import Pose
from pybullet_bridge.simulator import SimConfig, Simulator

CONFIG = yaml.safe_load(open("catkin_ws/src/pybullet_bridge/config/bridge.yaml"))["sim"]
POSES = yaml.safe_load(open("catkin_ws/src/pybullet_bridge/config/arm_poses.yaml"))


def run(sim, seconds, linear=0.0):
    events = []
    for _ in range(int(seconds / sim.config.physics_step_s)):
        sim.command_velocity(linear, 0.0)
        events += sim.step()
    return events


def test_picked_ring_follows_the_tip():
    config = SimConfig.from_dict({**CONFIG, "kinect": {**CONFIG["kinect"], "width": 160, "height": 120}})
    sim = Simulator(
        load_world("tests/worlds/bridge_room.yaml"), config, noise=False, seed=1, start=Pose(1.0, -1.55)
    )
    try:
        names = POSES["joint_names"]
        sim.command_arm(names, [(POSES["poses"]["reach_ring_right"], 2.0)])
        events = run(sim, 2.5)
        assert [e["event"] for e in events] == ["ring_picked"]
        sim.command_arm(names, [(POSES["poses"]["hold_ring"], 1.5)])
        run(sim, 2.0, linear=-0.2)  # backwards: the well stands 5 cm ahead
        sim.render()
        ring_position, _ = pb.getBasePositionAndOrientation(
            sim.scene.ring_bodies[0], physicsClientId=sim.client
        )
        tip = sim.tip_pose()[:3, 3]
        assert np.linalg.norm(np.array(ring_position) - tip) < 0.06
        assert ring_position[0] < 0.8, "the ring went with the robot"
    finally:
        sim.close()


def test_start_pose_inside_an_obstacle_is_rejected():
    world = load_world("tests/worlds/bridge_room.yaml")
    with pytest.raises(ValueError, match="overlaps wall:0"):
        Simulator(world, SimConfig.from_dict(CONFIG), noise=False, seed=1, start=Pose(1.9, 0.0))


def test_drawn_arm_ends_at_the_tip_and_stays_out_of_the_kinect_view():
    config = SimConfig.from_dict({**CONFIG, "kinect": {**CONFIG["kinect"], "width": 160, "height": 120}})
    sim = Simulator(load_world("tests/worlds/bridge_room.yaml"), config, noise=False, seed=1)
    try:
        for name in ("home", "toss_coin", "reach_ring_right", "hold_ring"):
            sim.command_arm(POSES["joint_names"], [(POSES["poses"][name], 1.0)])
            run(sim, 1.2)
            frame = sim.render()
            assert np.nanmin(frame.raw_depth) > 0.8, f"{name}: something right in front of the camera"
            position, orientation = pb.getBasePositionAndOrientation(
                sim.scene.arm_bodies[-1], physicsClientId=sim.client
            )
            axis = np.array(pb.getMatrixFromQuaternion(orientation)).reshape(3, 3)[:, 2]
            end = np.array(position) + axis * config.arm.link_lengths_m[-1] / 2.0
            assert np.linalg.norm(end - sim.tip_pose()[:3, 3]) < 1e-6, name
    finally:
        sim.close()
