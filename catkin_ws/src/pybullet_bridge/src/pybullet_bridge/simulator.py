"""The whole simulated world in sim time: scene, base, odometry, Kinect, arm, people, events.

`Simulator` has no ROS in it; nodes/bridge.py feeds it commands and publishes
what it returns, and the benchmark and tests can drive it directly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

import numpy as np
import pybullet as pb

from erazem_geometry.transforms import matrix_from_pose2d, matrix_from_translation_quaternion
from erazem_world.world import World
from pybullet_bridge.arm import ArmConfig, ArmController, link_transforms, mount_transform, tip_in_base
from pybullet_bridge.drive import (
    CollisionWorld,
    DiffDriveBase,
    DriveConfig,
    OdometryNoise,
    Pose,
    WheelOdometry,
)
from pybullet_bridge.events import EventConfig, EventMonitor
from pybullet_bridge.kinect import (
    Frame,
    Kinect,
    KinectConfig,
    Lamp,
    Lighting,
    ScanConfig,
    with_usable_renderer,
)
from pybullet_bridge.people import HearingConfig, People
from pybullet_bridge.render_worker import RenderPool, RenderWorkerError
from pybullet_bridge.scene import Appearance, build_arm, build_robot_body, build_scene, move_body, ring_yaw
from pybullet_bridge.world_changes import WorldChanges, check_finite

OPTICAL_RPY = (-math.pi / 2.0, 0.0, -math.pi / 2.0)


@dataclass(frozen=True)
class FrameConfig:
    """Static frames of the robot (metres, in the parent frame)."""

    base_link_z_m: float = 0.01
    camera_xyz: tuple = (0.10, 0.0, 0.34)


def _build(cls, values: dict | None):
    """A frozen config dataclass from a (possibly partial) dict; unknown keys are an error."""
    values = dict(values or {})
    names = {f.name for f in fields(cls)}
    unknown = sorted(set(values) - names)
    if unknown:
        raise ValueError(f"unknown {cls.__name__} parameter(s) {unknown}; known: {sorted(names)}")
    for key, value in values.items():
        if isinstance(value, list):
            values[key] = tuple(value)
    return cls(**values)


@dataclass(frozen=True)
class SimConfig:
    """Everything the simulator needs, grouped as in config/bridge.yaml."""

    physics_step_s: float = 1.0 / 120.0
    drive: DriveConfig = field(default_factory=DriveConfig)
    odometry_noise: OdometryNoise = field(default_factory=OdometryNoise)
    kinect: KinectConfig = field(default_factory=KinectConfig)
    scan: ScanConfig = field(default_factory=ScanConfig)
    lighting: Lighting = field(default_factory=Lighting)
    appearance: Appearance = field(default_factory=lambda: Appearance(colours={}))
    arm: ArmConfig = field(default_factory=ArmConfig)
    hearing: HearingConfig = field(default_factory=HearingConfig)
    events: EventConfig = field(default_factory=EventConfig)
    frames: FrameConfig = field(default_factory=FrameConfig)

    @classmethod
    def from_dict(cls, values: dict) -> SimConfig:
        """Build from the nested dict of config/bridge.yaml (rosparam ~sim)."""
        values = dict(values)
        lighting = dict(values.pop("lighting", {}) or {})
        lamps = tuple(Lamp(**lamp) for lamp in lighting.pop("lamps", []) or [])
        sections = {
            "drive": DriveConfig,
            "odometry_noise": OdometryNoise,
            "kinect": KinectConfig,
            "scan": ScanConfig,
            "appearance": Appearance,
            "arm": ArmConfig,
            "hearing": HearingConfig,
            "events": EventConfig,
            "frames": FrameConfig,
        }
        built = {name: _build(section, values.pop(name, None)) for name, section in sections.items()}
        built["lighting"] = _build(Lighting, {**lighting, "lamps": lamps})
        if isinstance(built["appearance"].colours, dict):
            colours = {k: tuple(v) for k, v in built["appearance"].colours.items()}
            built["appearance"] = _build(Appearance, {**built["appearance"].__dict__, "colours": colours})
        return _build(cls, {**values, **built})


def static_frames(config: SimConfig) -> list[tuple[str, str, np.ndarray]]:
    """(parent, child, 4 x 4) of every fixed frame of the robot."""
    optical = matrix_from_translation_quaternion((0.0, 0.0, 0.0), pb.getQuaternionFromEuler(OPTICAL_RPY))
    return [
        (
            "base_footprint",
            "base_link",
            matrix_from_translation_quaternion((0, 0, config.frames.base_link_z_m), (0, 0, 0, 1)),
        ),
        (
            "base_link",
            "camera_link",
            matrix_from_translation_quaternion(config.frames.camera_xyz, (0, 0, 0, 1)),
        ),
        ("camera_link", "camera_rgb_frame", np.eye(4)),
        ("camera_link", "camera_depth_frame", np.eye(4)),
        ("camera_rgb_frame", "camera_rgb_optical_frame", optical),
        ("camera_depth_frame", "camera_depth_optical_frame", optical),
        ("base_link", "arm_base_link", mount_transform(config.arm)),
    ]


class Simulator:
    """One PyBullet world advanced in fixed physics steps of sim time."""

    def __init__(
        self,
        world: World,
        config: SimConfig,
        noise: bool,
        seed: int,
        start: Pose | None = None,
        gui: bool = False,
        render_processes: int = 0,
    ):
        self.world = replace(world, cylinders=list(world.cylinders))  # fault tests move its wells
        self.config = config
        self.noise = noise
        self.time = 0.0
        self.steps = 0
        self.client = pb.connect(pb.GUI if gui else pb.DIRECT)
        kinect_config = config.kinect if gui else with_usable_renderer(self.client, config.kinect)
        self.renderer = kinect_config.renderer
        if gui:  # building with the window drawing every change is very slow
            pb.configureDebugVisualizer(pb.COV_ENABLE_RENDERING, 0, physicsClientId=self.client)
        self.scene = build_scene(self.client, world, config.appearance, with_floor=gui)
        self.scene.arm_bodies = build_arm(self.client, config.appearance, config.arm.capsule_lengths_m)
        body_height = config.arm.mount_xyz[2] + config.frames.base_link_z_m
        self._robot_body = (
            build_robot_body(self.client, config.appearance, config.drive.radius_m, body_height)
            if gui
            else None
        )
        if gui:
            pb.configureDebugVisualizer(pb.COV_ENABLE_RENDERING, 1, physicsClientId=self.client)
        self.collisions = CollisionWorld(world)
        start = start or Pose(world.robot.x, world.robot.y, world.robot.yaw)
        blocked = self.collisions.obstacle_hit(start.x, start.y, config.drive.radius_m)
        if blocked is not None:
            self.close()
            raise ValueError(f"{world.path}: robot start ({start.x}, {start.y}) overlaps {blocked}")
        self.base = DiffDriveBase(config.drive, self.collisions, start)
        self.odometry = WheelOdometry(
            config.drive.wheel_separation_m, config.odometry_noise if noise else None, seed + 1
        )
        self.kinect = Kinect(
            self.client, kinect_config, config.lighting, config.appearance.floor_rgba, noise, seed + 2
        )
        self.arm = ArmController(config.arm)
        self.people = People(world, config.hearing, seed + 3)
        self.events = EventMonitor(self.world, config.events)
        self.changes = WorldChanges(self.world, self.collisions, config.drive.radius_m)
        self._statics = {child: matrix for _, child, matrix in static_frames(config)}
        self._held_offset: np.ndarray | None = None
        self._ring_matrices: dict[int, np.ndarray] = {}
        self._render_key: bytes | None = None
        self._render_pose = np.eye(4)
        self.render_errors: list[str] = []  # why the render workers were given up (the bridge logs them)
        self._worker = None
        if render_processes > 0:
            try:
                self._worker = RenderPool(world, config, render_processes)
            except Exception:
                self.close()
                raise

    def close(self) -> None:
        """Stop the render worker, disconnect PyBullet and remove the scene's temporary textures."""
        if getattr(self, "_worker", None) is not None:
            self._worker.close()
            self._worker = None
        if pb.isConnected(self.client):
            pb.disconnect(self.client)
        self.scene.remove_textures()

    # --- poses -------------------------------------------------------------
    def base_pose(self) -> np.ndarray:
        """True map -> base_footprint."""
        return matrix_from_pose2d(self.base.pose.x, self.base.pose.y, self.base.pose.yaw)

    def base_link_pose(self) -> np.ndarray:
        return self.base_pose() @ self._statics["base_link"]

    def optical_pose(self) -> np.ndarray:
        """True map -> camera_depth_optical_frame (the one render serves rgb and depth)."""
        s = self._statics
        return (
            self.base_link_pose()
            @ s["camera_link"]
            @ s["camera_depth_frame"]
            @ s["camera_depth_optical_frame"]
        )

    def tip_pose(self) -> np.ndarray:
        """True map -> arm_tip_link."""
        return self.base_link_pose() @ tip_in_base(self.config.arm, self.arm.positions)

    # --- commands ----------------------------------------------------------
    def command_velocity(self, linear: float, angular: float) -> None:
        self.base.command(linear, angular, self.time)

    def command_arm(self, joint_names: list[str], points: list[tuple[list[float], float]]) -> None:
        self.arm.command(joint_names, points, self.time)

    def say(self, text: str) -> tuple[str, str] | None:
        """(person id, reply) if someone hears the robot say `text` now."""
        pose = self.base.pose
        return self.people.answer(text, pose.x, pose.y, pose.yaw, self.time)

    def image_shown(self) -> None:
        self.people.image_shown(self.time)

    # --- faults (the bridge's /sim services; tests and benchmarks only) -----
    def teleport_robot(self, x: float, y: float, yaw: float) -> str:
        """Kidnap the robot to (x, y, yaw); odometry does not see it. A ValueError says why not."""
        check_finite(x, y, yaw)
        blocked = self.collisions.obstacle_hit(x, y, self.config.drive.radius_m)
        if blocked is not None:
            raise ValueError(f"the robot at ({x:.2f}, {y:.2f}) would overlap {blocked}")
        old = self.base.pose
        self.base.teleport(Pose(x, y, yaw))
        return f"robot teleported {math.hypot(x - old.x, y - old.y):.2f} m to ({x:.2f}, {y:.2f}, {yaw:.2f})"

    def place_object(self, name: str, x: float, y: float) -> str:
        """'cylinder:<colour>' moves that well to (x, y), 'ring:<colour>' that ring (at its height),
        'cube' drops an obstacle cube there.

        A ValueError says why it cannot.
        """
        if name == "cube":
            return self.changes.drop_cube(x, y, self.base.pose)
        kind, _, colour = name.partition(":")
        if kind == "cylinder" and colour:
            return self.changes.move_cylinder(colour, x, y, self.base.pose)
        if kind == "ring" and colour:
            return self._move_ring(colour, x, y)
        raise ValueError(f"object {name!r} is none of 'cube', 'cylinder:<colour>', 'ring:<colour>'")

    def _move_ring(self, colour: str, x: float, y: float) -> str:
        """Hang the ring of `colour` at (x, y), at its height, its hole turned to look along the
        normal of the wall nearest to its new place as every hung ring's does (scene.ring_yaw; a
        ring moved from a south wall to an east one kept facing north and showed the robot only
        its edge): the renderer draws it there and a pick-up counts there. A ring in the arm or
        on the floor stays."""
        check_finite(x, y)
        index = next((i for i, r in enumerate(self.world.rings) if r.colour == colour), None)
        if index is None:
            colours = sorted(r.colour for r in self.world.rings)
            raise ValueError(f"no {colour!r} ring in world {self.world.name} (it has {colours})")
        if index == self.events.held_ring or index in self.events.dropped_rings:
            raise ValueError(f"ring:{colour} is in the arm or on the floor, not where it hung")
        old = self.world.rings[index]
        matrix = self._ring_matrix(index).copy()
        turn = ring_yaw(self.world, x, y) - ring_yaw(self.world, old.x, old.y)
        matrix[:3, :3] = matrix_from_pose2d(0.0, 0.0, turn)[:3, :3] @ matrix[:3, :3]
        matrix[:2, 3] = (x, y)
        self._ring_matrices[index] = matrix
        self.events.ring_positions[index] = matrix[:3, 3].copy()
        self.world.rings[index] = replace(old, x=float(x), y=float(y))
        return f"ring:{colour} moved from ({old.x:.2f}, {old.y:.2f}) to ({x:.2f}, {y:.2f})"

    @property
    def hook_loaded(self) -> bool:
        """The arm's hook contact switch: closed while a ring hangs on the hook."""
        return self.events.held_ring is not None

    # --- time --------------------------------------------------------------
    def step(self) -> list[dict]:
        """Advance one physics step; returns the events of that step."""
        dt = self.config.physics_step_s
        self.steps += 1
        self.time = self.steps * dt  # no accumulated rounding over long runs
        distance, rotation = self.base.step(dt, self.time)
        self.odometry.update(distance, rotation, dt)
        self.arm.step(self.time, dt)
        tip = self.tip_pose()
        pose = self.base.pose
        was_held = self.events.held_ring
        events = self.events.collision(self.time, self.base.touching)
        events += self.events.update(self.time, (pose.x, pose.y, pose.yaw), tip[:3, 3])
        held = self.events.held_ring
        if held is not None:
            if was_held is None:
                self._held_offset = np.linalg.inv(tip) @ self._ring_matrix(held)
            ring_matrix = tip @ self._held_offset
            self.events.ring_positions[held] = ring_matrix[:3, 3]
            self._ring_matrices[held] = ring_matrix
        elif was_held is not None:  # dropped: it lies flat on the floor where the tip let it go
            self._ring_matrices[was_held] = matrix_from_translation_quaternion(
                self.events.ring_positions[was_held], (0.0, 0.0, 0.0, 1.0)
            )
        return events

    def _ring_matrix(self, index: int) -> np.ndarray:
        if index in self._ring_matrices:
            return self._ring_matrices[index]
        position, orientation = pb.getBasePositionAndOrientation(
            self.scene.ring_bodies[index], physicsClientId=self.client
        )
        return matrix_from_translation_quaternion(position, orientation)

    def render(self) -> Frame:
        """Render the Kinect at the current sim time."""
        self.start_render()
        return self.finish_render()

    def start_render(self) -> None:
        """Begin the Kinect's frame of the current sim time.

        With render workers (the constructor's `render_processes`) the scene's moving
        bodies are sent to them and the frame renders while the caller steps on;
        without them it renders here.
        `finish_render` returns the frame either way.
        """
        if self._render_key is not None:
            raise RuntimeError("start_render() twice without finish_render()")
        optical_pose = self.optical_pose()
        placements = self._moving_bodies()
        for part, matrix in placements.items():  # also keeps a GUI window true
            move_body(self.client, self.scene.body(*part), matrix)
        self._render_key, self._render_pose = self._scene_key(optical_pose), optical_pose
        if not self.kinect.needs_render(self._render_key):
            return
        if self._worker is not None:
            try:
                self._worker.request(optical_pose, placements)
                return
            except RenderWorkerError as exc:
                self._stop_workers(exc)
        self._render_here(optical_pose, self._render_key)

    def _render_here(self, optical_pose: np.ndarray, key: bytes) -> None:
        """Render in this process's client (the moving bodies are already placed)."""
        if self._robot_body is not None:  # out of the Kinect's way, which sits inside it
            move_body(
                self.client, self._robot_body, matrix_from_translation_quaternion((0, 0, -10), (0, 0, 0, 1))
            )
        self.kinect.accept_render(*self.kinect.render_clean(optical_pose), key)
        if self._robot_body is not None:
            body = self.base_pose()
            body[2, 3] = (self.config.arm.mount_xyz[2] + self.config.frames.base_link_z_m) / 2.0
            move_body(self.client, self._robot_body, body)

    def finish_render(self) -> Frame:
        """The frame begun by `start_render`, with fresh depth noise (waits for the render workers)."""
        if self._render_key is None:
            raise RuntimeError("finish_render() without start_render()")
        key, self._render_key = self._render_key, None
        if self._worker is not None and self._worker.pending:
            try:
                rgb, raw = self.kinect.shade(*self._worker.result(), self._render_pose)
                self.kinect.accept_render(rgb, raw, key)
            except RenderWorkerError as exc:
                self._stop_workers(exc)
                self._render_here(self._render_pose, key)
        return self.kinect.frame()

    def _stop_workers(self, error: Exception) -> None:
        """A render worker failed: go on rendering here, and keep the reason for the caller to report."""
        self.render_errors.append(f"{error}; rendering in the simulator's own process from now on")
        self._worker.close()
        self._worker = None

    def render_stats(self) -> str:
        """What the render worker did, for the log ('' without one)."""
        worker = self._worker
        if worker is None or not worker.rendered:
            return ""
        return (
            f"render workers: {worker.rendered} renders, {1e3 * worker.render_wall_s / worker.rendered:.0f} ms wall "
            f"(slowest band) and {1e3 * worker.render_cpu_s / worker.rendered:.0f} ms CPU (all bands) each, "
            f"waited for {worker.waited_s:.1f} s"
        )

    @property
    def render_wait_s(self) -> float:
        """Wall seconds `finish_render` waited for the render workers (0 without them)."""
        return self._worker.waited_s if self._worker is not None else 0.0

    def _scene_key(self, optical_pose: np.ndarray) -> bytes:
        """What can change in the Kinect's view, to 0.1 mm / 0.1 mrad: camera pose, arm joints, rings, changes."""
        parts = [
            optical_pose,
            self.arm.positions,
            *self._ring_matrices.values(),
            *self.changes.placements().values(),
        ]
        return np.round(np.concatenate([np.ravel(p) for p in parts]), 4).tobytes()

    def _moving_bodies(self) -> dict[tuple[str, int], np.ndarray]:
        """Poses of what moves in the scene: rings that were moved, each arm link's capsule, and
        the wells and cubes a fault test changed.

        A capsule is centred on its z axis, so it sits halfway between its joint and the next.
        """
        placements = {("ring", index): matrix for index, matrix in self._ring_matrices.items()}
        placements |= self.changes.placements()
        frame = self.base_link_pose() @ mount_transform(self.config.arm)
        transforms = link_transforms(self.config.arm, self.arm.positions)
        for index, (step, length) in enumerate(zip(transforms, self.config.arm.capsule_lengths_m)):
            frame = frame @ step
            centre = frame.copy()
            centre[:3, 3] += frame[:3, 2] * (length / 2.0)
            placements[("arm", index)] = centre
        return placements
