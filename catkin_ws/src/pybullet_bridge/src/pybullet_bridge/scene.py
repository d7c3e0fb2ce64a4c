"""Builds an Erazem world in a PyBullet client: walls, faces, rings, wells (and a floor for the GUI).

Everything here is visual geometry for the camera; the robot's collisions are
solved analytically in `drive.py` against the same `World` walls and
cylinders, so the rendered world and the collision world cannot disagree.
"""

from __future__ import annotations

import math
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
import pybullet as pb

from erazem_geometry.transforms import quaternion_from_matrix
from erazem_world.faces import FACE_PICTURE_SIZE_M, face_image
from erazem_world.world import World
from pybullet_bridge.meshes import picture_quad, torus, write_obj
from pybullet_bridge.world_changes import DROPPED_CUBE_HEIGHT_M, DROPPED_CUBE_SIZE_M, MAX_DROPPED_CUBES


@dataclass(frozen=True)
class Appearance:
    """Colours (RGBA, 0..1) and sizes of what the scene shows."""

    colours: dict
    wall_rgba: tuple = (0.95, 0.95, 0.95, 1.0)
    floor_rgba: tuple = (0.55, 0.55, 0.55, 1.0)
    floor_half_extent_m: float = 15.0
    ring_major_radius_m: float = 0.07
    ring_tube_radius_m: float = 0.015
    arm_rgba: tuple = (0.25, 0.25, 0.28, 1.0)
    arm_link_radius_m: float = 0.02
    face_texture_px: int = 256
    face_wall_offset_m: float = 0.005


@dataclass
class Scene:
    """PyBullet body ids of the built world (rings move when the arm holds them)."""

    wall_bodies: list = field(default_factory=list)
    face_bodies: dict = field(default_factory=dict)
    ring_bodies: list = field(default_factory=list)
    arm_bodies: list = field(default_factory=list)
    cylinder_bodies: list = field(default_factory=list)
    cube_bodies: list = field(default_factory=list)  # hidden until a fault test drops a cube
    floor_body: int = -1
    texture_dir: Path | None = None

    def body(self, kind: str, index: int) -> int:
        """The body of a part that moves: ("ring" | "arm" | "cylinder" | "cube", i)."""
        bodies = {
            "ring": self.ring_bodies,
            "arm": self.arm_bodies,
            "cylinder": self.cylinder_bodies,
            "cube": self.cube_bodies,
        }
        return bodies[kind][index]

    def remove_textures(self) -> None:
        """Delete the temporary folder of face textures and meshes."""
        if self.texture_dir is not None:
            shutil.rmtree(self.texture_dir, ignore_errors=True)


def _static_body(client: int, visual: int, position, yaw: float = 0.0) -> int:
    """A massless, collision-free body (collisions are analytic, see drive.py) without specular glare."""
    body = pb.createMultiBody(
        baseMass=0.0,
        baseCollisionShapeIndex=-1,
        baseVisualShapeIndex=visual,
        basePosition=list(position),
        baseOrientation=pb.getQuaternionFromEuler([0.0, 0.0, yaw]),
        physicsClientId=client,
    )
    pb.changeVisualShape(body, -1, specularColor=[0.0, 0.0, 0.0], physicsClientId=client)
    return body


def ring_yaw(world: World, x: float, y: float) -> float:
    """Yaw that makes a ring's hole look along the normal of its nearest wall."""
    nearest = min(world.walls, key=lambda wall: wall.distance_to(x, y))
    return nearest.yaw + math.pi / 2.0


def build_scene(client: int, world: World, appearance: Appearance, with_floor: bool) -> Scene:
    """Create every visual body of `world` in `client`; returns their ids.

    The Kinect draws the floor itself (kinect.py: half the pixels, for a fraction
    of the renderer's cost), so a floor body is only needed for the GUI window.
    """
    scene = Scene(texture_dir=Path(tempfile.mkdtemp(prefix="erazem-textures-")))
    if with_floor:
        floor_visual = pb.createVisualShape(
            pb.GEOM_BOX,
            halfExtents=[appearance.floor_half_extent_m, appearance.floor_half_extent_m, 0.005],
            rgbaColor=list(appearance.floor_rgba),
            physicsClientId=client,
        )
        scene.floor_body = _static_body(client, floor_visual, (0.0, 0.0, -0.005))
    for wall in world.walls:
        visual = pb.createVisualShape(
            pb.GEOM_BOX,
            halfExtents=[wall.length / 2.0, wall.thickness / 2.0, wall.height / 2.0],
            rgbaColor=list(appearance.wall_rgba),
            physicsClientId=client,
        )
        scene.wall_bodies.append(_static_body(client, visual, (wall.x, wall.y, wall.height / 2.0), wall.yaw))
    quad_path = scene.texture_dir / "picture.obj"
    write_obj(picture_quad(FACE_PICTURE_SIZE_M), quad_path)
    for person in world.people:
        image = face_image(person, size_px=appearance.face_texture_px)
        texture_path = scene.texture_dir / f"{person.id}.png"
        cv2.imwrite(str(texture_path), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
        visual = pb.createVisualShape(
            pb.GEOM_MESH, fileName=str(quad_path), rgbaColor=[1, 1, 1, 1], physicsClientId=client
        )
        offset = appearance.face_wall_offset_m
        position = (
            person.x + offset * math.cos(person.yaw),
            person.y + offset * math.sin(person.yaw),
            person.z,
        )
        body = _static_body(client, visual, position, person.yaw)
        texture = pb.loadTexture(str(texture_path), physicsClientId=client)
        pb.changeVisualShape(body, -1, textureUniqueId=texture, physicsClientId=client)
        scene.face_bodies[person.id] = body
    ring_path = scene.texture_dir / "ring.obj"
    write_obj(torus(appearance.ring_major_radius_m, appearance.ring_tube_radius_m), ring_path)
    for ring in world.rings:
        visual = pb.createVisualShape(
            pb.GEOM_MESH,
            fileName=str(ring_path),
            rgbaColor=list(appearance.colours[ring.colour]),
            physicsClientId=client,
        )
        scene.ring_bodies.append(
            _static_body(client, visual, (ring.x, ring.y, ring.z), ring_yaw(world, ring.x, ring.y))
        )
    for cylinder in world.cylinders:
        visual = pb.createVisualShape(
            pb.GEOM_CYLINDER,
            radius=cylinder.radius,
            length=cylinder.height,
            rgbaColor=list(appearance.colours[cylinder.colour]),
            physicsClientId=client,
        )
        scene.cylinder_bodies.append(
            _static_body(client, visual, (cylinder.x, cylinder.y, cylinder.height / 2.0))
        )
    cube_half = (DROPPED_CUBE_SIZE_M / 2.0, DROPPED_CUBE_SIZE_M / 2.0, DROPPED_CUBE_HEIGHT_M / 2.0)
    for _ in range(MAX_DROPPED_CUBES):
        visual = pb.createVisualShape(
            pb.GEOM_BOX,
            halfExtents=list(cube_half),
            rgbaColor=list(appearance.wall_rgba),
            physicsClientId=client,
        )
        scene.cube_bodies.append(_static_body(client, visual, (0.0, 0.0, -10.0)))
    return scene


def build_arm(client: int, appearance: Appearance, link_lengths_m: tuple) -> list[int]:
    """One capsule per arm link (shoulder post, upper arm, forearm, wrist), placed by `move_body`."""
    bodies = []
    for length in link_lengths_m:
        visual = pb.createVisualShape(
            pb.GEOM_CAPSULE,
            radius=appearance.arm_link_radius_m,
            length=length,
            rgbaColor=list(appearance.arm_rgba),
            physicsClientId=client,
        )
        bodies.append(_static_body(client, visual, (0.0, 0.0, -10.0)))
    return bodies


def build_robot_body(client: int, appearance: Appearance, radius_m: float, height_m: float) -> int:
    """The base as a cylinder, for the GUI window only (the Kinect sits inside it)."""
    visual = pb.createVisualShape(
        pb.GEOM_CYLINDER,
        radius=radius_m,
        length=height_m,
        rgbaColor=list(appearance.arm_rgba),
        physicsClientId=client,
    )
    return _static_body(client, visual, (0.0, 0.0, -10.0))


def move_body(client: int, body: int, matrix: np.ndarray) -> None:
    """Place a body at a 4 x 4 pose (used for a ring that travels with the arm)."""
    pb.resetBasePositionAndOrientation(
        body, matrix[:3, 3].tolist(), list(quaternion_from_matrix(matrix)), physicsClientId=client
    )
