"""Faults the simulator can be asked for mid-run: a kidnapped robot, a moved well, a dropped cube.

Each change must be real for everything downstream: the base collides with it, the
Kinect sees it (in the render workers too), and odometry does not notice a kidnap.
"""

import math

import numpy as np
import pytest
import yaml

from erazem_world.loader import load_world
from pybullet_bridge.drive import Pose
from pybullet_bridge.simulator import SimConfig, Simulator
from pybullet_bridge.world_changes import MAX_DROPPED_CUBES

CONFIG = yaml.safe_load(open("catkin_ws/src/pybullet_bridge/config/bridge.yaml"))["sim"]
ROOM = "tests/worlds/bridge_room.yaml"  # 4 m square, a face at (1.94, 0), the green well at (1.35, -1.55)


def small_sim(render_processes: int = 0) -> Simulator:
    """The room at 160 x 120 px, the robot at (0, 0) facing the face wall."""
    config = SimConfig.from_dict({**CONFIG, "kinect": {**CONFIG["kinect"], "width": 160, "height": 120}})
    return Simulator(
        load_world(ROOM),
        config,
        noise=False,
        seed=1,
        start=Pose(0.0, 0.0, 0.0),
        render_processes=render_processes,
    )


def drive(sim: Simulator, seconds: float, linear: float, angular: float = 0.0) -> list[dict]:
    events = []
    for _ in range(int(seconds / sim.config.physics_step_s)):
        sim.command_velocity(linear, angular)
        events += sim.step()
    return events


def centre_depth(sim: Simulator) -> float:
    """Median depth (m) of the centre 10 x 10 pixels of a fresh frame."""
    depth = sim.render().raw_depth
    h, w = depth.shape
    return float(np.nanmedian(depth[h // 2 - 5 : h // 2 + 5, w // 2 - 5 : w // 2 + 5]))


def test_a_kidnapped_robot_is_elsewhere_but_its_odometry_does_not_know():
    sim = small_sim()
    try:
        drive(sim, 1.0, 0.2)
        odom_before = (sim.odometry.pose.x, sim.odometry.pose.y, sim.odometry.pose.yaw)
        text = sim.teleport_robot(-1.0, 0.0, 0.0)
        assert "teleported" in text and "(-1.00, 0.00" in text
        assert (sim.base.pose.x, sim.base.pose.y) == (-1.0, 0.0)
        assert sim.base.linear == 0.0, "a teleported robot stands still"
        sim.step()
        odom_after = (sim.odometry.pose.x, sim.odometry.pose.y, sim.odometry.pose.yaw)
        assert odom_after == pytest.approx(odom_before, abs=1e-3)
        # the face wall at x = 2 is now ~3 m ahead of the camera instead of ~1.8 m
        assert centre_depth(sim) > 2.7
    finally:
        sim.close()


@pytest.mark.parametrize(
    ("pose", "reason"),
    [
        ((1.9, 0.0, 0.0), "overlap wall:0"),
        ((1.35, -1.5, 0.0), "overlap cylinder:green"),
        ((math.nan, 0, 0), "finite"),
    ],
)
def test_teleporting_into_an_obstacle_is_refused_with_the_reason(pose, reason):
    sim = small_sim()
    try:
        with pytest.raises(ValueError, match=reason):
            sim.teleport_robot(*pose)
        assert (sim.base.pose.x, sim.base.pose.y) == (0.0, 0.0)
    finally:
        sim.close()


@pytest.mark.parametrize("render_processes", [0, 2])
def test_a_moved_well_is_seen_and_hit_at_its_new_place_and_gone_from_the_old(render_processes):
    sim = small_sim(render_processes)
    try:
        assert centre_depth(sim) > 1.7  # the face wall
        text = sim.place_object("cylinder:green", 1.0, 0.0)
        assert text == "cylinder:green moved from (1.35, -1.55) to (1.00, 0.00)"
        # the camera sits a few cm ahead of the base centre: the well's front is ~0.8 m ahead
        assert 0.7 < centre_depth(sim) < 0.9
        drive(sim, 4.0, 0.3)
        assert sim.base.pose.x == pytest.approx(1.0 - 0.12 - sim.config.drive.radius_m, abs=0.01)
        assert sim.collisions.obstacle_hit(1.35, -1.55, 0.1) is None, "the old place is free"
        assert sim.world.cylinders[0].x == 1.0, "events (coin tosses) see the well at its new place"
    finally:
        sim.close()


@pytest.mark.parametrize(
    ("colour", "xy", "reason"),
    [
        ("red", (1.0, 0.0), "no 'red' cylinder in world bridge_room"),
        ("green", (1.9, 1.0), "from an obstacle"),
        ("green", (0.25, 0.0), "from the robot"),
        ("green", (math.inf, 0.0), "not finite"),
    ],
)
def test_a_well_cannot_be_moved_onto_something(colour, xy, reason):
    sim = small_sim()
    try:
        with pytest.raises(ValueError, match=reason):
            sim.place_object(f"cylinder:{colour}", *xy)
        assert (sim.world.cylinders[0].x, sim.world.cylinders[0].y) == (1.35, -1.55)
    finally:
        sim.close()


@pytest.mark.parametrize("render_processes", [0, 2])
def test_a_dropped_cube_blocks_the_path_and_the_kinect_sees_it(render_processes):
    sim = small_sim(render_processes)
    try:
        assert sim.place_object("cube", 1.0, 0.0) == "cube 1 dropped at (1.00, 0.00)"
        assert 0.7 < centre_depth(sim) < 0.9  # its face 0.85 m from the base centre
        events = drive(sim, 4.0, 0.3)
        assert sim.base.pose.x == pytest.approx(1.0 - 0.15 - sim.config.drive.radius_m, abs=0.01)
        assert events and all(e["event"] == "collision" and e["with"] == "cube:1" for e in events), events
    finally:
        sim.close()


def test_an_unknown_object_is_refused_by_name():
    sim = small_sim()
    try:
        with pytest.raises(ValueError, match="'face:woman_a' is none of 'cube', 'cylinder:<colour>'"):
            sim.place_object("face:woman_a", 1.0, 0.0)
    finally:
        sim.close()


def upper_depth(sim: Simulator) -> np.ndarray:
    """Depth (m, NaN as far) of a fresh frame's upper half, where no floor is."""
    depth = sim.render().raw_depth
    return np.nan_to_num(depth[: depth.shape[0] // 2], nan=9.0)


@pytest.mark.parametrize("render_processes", [0, 2])
def test_a_moved_ring_is_seen_and_picked_at_its_new_place(render_processes):
    sim = small_sim(render_processes)
    try:
        sim.teleport_robot(-1.0, -0.45, -math.pi / 2)  # 1.5 m from the south wall, looking at it
        bare_wall = upper_depth(sim)
        text = sim.place_object("ring:green", -1.0, -1.9)
        assert text == "ring:green moved from (1.00, -1.90) to (-1.00, -1.90)"
        nearer = bare_wall - upper_depth(sim)
        assert np.sum(nearer > 0.04) > 20, "the Kinect sees the ring where it now hangs"
        assert (sim.world.rings[0].x, sim.world.rings[0].y, sim.world.rings[0].z) == (-1.0, -1.9, 0.78)
        assert sim.events.ring_positions[0] == pytest.approx([-1.0, -1.9, 0.78])
        sim.events.update(1.0, (-1.0, -1.5, -math.pi / 2), np.array([1.0, -1.9, 0.78]))
        assert sim.events.held_ring is None, "nothing to pick where it hung"
        events = sim.events.update(2.0, (-1.0, -1.5, -math.pi / 2), np.array([-1.0, -1.88, 0.78]))
        assert [e["event"] for e in events] == ["ring_picked"]
        with pytest.raises(ValueError, match="in the arm or on the floor"):
            sim.place_object("ring:green", 0.0, -1.9)
    finally:
        sim.close()


@pytest.mark.parametrize(
    ("name", "xy", "reason"),
    [
        ("ring:red", (0.0, -1.9), "no 'red' ring in world bridge_room"),
        ("ring:green", (0.0, math.nan), "not finite"),
    ],
)
def test_a_ring_cannot_be_moved_to_nowhere(name, xy, reason):
    sim = small_sim()
    try:
        with pytest.raises(ValueError, match=reason):
            sim.place_object(name, *xy)
        assert (sim.world.rings[0].x, sim.world.rings[0].y) == (1.0, -1.9)
    finally:
        sim.close()


def test_a_cube_is_not_dropped_on_the_robot_and_the_scene_holds_a_few():
    sim = small_sim()
    try:
        with pytest.raises(ValueError, match="from the robot"):
            sim.place_object("cube", 0.2, 0.0)
        for i in range(MAX_DROPPED_CUBES):
            sim.place_object("cube", -1.0, -1.5 + i * 0.5)
        with pytest.raises(ValueError, match=f"already {MAX_DROPPED_CUBES} cubes"):
            sim.place_object("cube", -1.0, 1.0)
    finally:
        sim.close()


def test_a_ring_moved_to_another_wall_turns_to_face_out_from_it():
    """Moved from the south wall to hang 12 cm in front of the east one, the ring's hole must look
    west into the room, as every hung ring's does (it kept facing north: only its edge was seen)."""
    from erazem_geometry.camera import PinholeCamera
    from ring_detector.detector import RingParams, detect_rings

    config = SimConfig.from_dict({**CONFIG, "kinect": {**CONFIG["kinect"], "width": 320, "height": 240}})
    sim = Simulator(load_world(ROOM), config, noise=False, seed=1, start=Pose(0.0, 0.0, 0.0))
    try:
        sim.place_object("ring:green", 1.83, 0.6)
        camera = PinholeCamera.from_fov(320, 240, math.radians(config.kinect.horizontal_fov_deg))
        found = []
        for x, y in [(0.2, 0.6), (0.0, 0.2), (0.3, 1.0)]:
            yaw = math.atan2(0.6 - y, 1.83 - x)
            sim.teleport_robot(x, y, yaw)
            frame, pose = sim.render(), sim.optical_pose()
            rings = detect_rings(frame.rgb, frame.depth, camera, pose, RingParams())
            found.append(
                any(np.hypot(r.position_map[0] - 1.83, r.position_map[1] - 0.6) < 0.05 for r in rings)
            )
        assert all(found), f"the moved ring was seen from the room side in {found}"
    finally:
        sim.close()
