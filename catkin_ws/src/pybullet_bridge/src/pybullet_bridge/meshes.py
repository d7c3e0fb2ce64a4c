"""Triangle meshes the simulator builds itself: textured picture quads and tori.

PyBullet maps a texture onto a box only as a sliver, so a face picture is a
two-triangle quad with explicit texture coordinates; rings are tori generated
here. Pure numpy: `write_obj` saves them for `createVisualShape(GEOM_MESH, fileName=...)`
(the EGL renderer ignores inline vertex lists).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Mesh:
    """Vertices (N x 3, metres, body frame), triangle indices (M x 3), uvs (N x 2), normals (N x 3)."""

    vertices: np.ndarray
    indices: np.ndarray
    uvs: np.ndarray
    normals: np.ndarray


def picture_quad(edge_m: float) -> Mesh:
    """A square picture of side `edge_m` in the body's y-z plane, facing the body's +x axis.

    A body with yaw = the person's yaw shows the picture to whoever stands in
    front of it. Seen from +x (z up) the viewer's right is +y, so the image's
    left column (u = 0) sits at -y and its top row (v = 0, as PyBullet reads
    textures) at +z: neither mirrored nor upside down.
    """
    h = edge_m / 2.0
    vertices = np.array([[0.0, -h, h], [0.0, h, h], [0.0, h, -h], [0.0, -h, -h]])
    uvs = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    indices = np.array([[0, 2, 1], [0, 3, 2]])
    normals = np.tile([1.0, 0.0, 0.0], (4, 1))
    return Mesh(vertices, indices, uvs, normals)


def torus(major_radius_m: float, tube_radius_m: float, segments: int = 32, tube_segments: int = 12) -> Mesh:
    """A torus around the body's x axis (its hole looks along x), centred at the origin."""
    if not 0.0 < tube_radius_m < major_radius_m:
        raise ValueError(f"torus needs 0 < tube radius ({tube_radius_m}) < major radius ({major_radius_m})")
    phi = np.linspace(0.0, 2.0 * math.pi, segments, endpoint=False)
    theta = np.linspace(0.0, 2.0 * math.pi, tube_segments, endpoint=False)
    phi_g, theta_g = np.meshgrid(phi, theta, indexing="ij")
    ring_y, ring_z = np.cos(phi_g), np.sin(phi_g)
    radial = major_radius_m + tube_radius_m * np.cos(theta_g)
    x = tube_radius_m * np.sin(theta_g)
    vertices = np.stack([x, radial * ring_y, radial * ring_z], axis=-1).reshape(-1, 3)
    normals = np.stack([np.sin(theta_g), np.cos(theta_g) * ring_y, np.cos(theta_g) * ring_z], axis=-1)
    normals = normals.reshape(-1, 3)
    uvs = np.stack([phi_g / (2 * math.pi), theta_g / (2 * math.pi)], axis=-1).reshape(-1, 2)
    i, j = np.meshgrid(np.arange(segments), np.arange(tube_segments), indexing="ij")
    a = i * tube_segments + j
    b = ((i + 1) % segments) * tube_segments + j
    c = ((i + 1) % segments) * tube_segments + (j + 1) % tube_segments
    d = i * tube_segments + (j + 1) % tube_segments
    indices = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return Mesh(vertices, indices, uvs, normals)


def write_obj(mesh: Mesh, path) -> None:
    """Save as a Wavefront OBJ with uvs and normals (both PyBullet renderers load these)."""
    lines = [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in mesh.vertices]
    lines += [f"vt {u:.6f} {1.0 - v:.6f}" for u, v in mesh.uvs]
    lines += [f"vn {x:.6f} {y:.6f} {z:.6f}" for x, y, z in mesh.normals]
    lines += ["f " + " ".join(f"{i + 1}/{i + 1}/{i + 1}" for i in tri) for tri in mesh.indices]
    with open(path, "w") as handle:
        handle.write("\n".join(lines) + "\n")
