"""Likelihood-field laser model (Probabilistic Robotics 6.4, amcl's likelihood_field).

The distance from every map cell to the nearest wall surface is precomputed
once and capped at max_distance. A beam endpoint at distance d from a wall has
likelihood z_hit * N(d; 0, sigma_hit) + z_rand / range_max; beams at or past
range_max, or below range_min, carry no information and are skipped.
Endpoints are computed for all particles x beams at once.

The distance comes from a signed field: outside walls, the grid's distance
transform (wall_distance) less half a cell; inside, minus the distance to the
nearest non-wall cell less half a cell. It is read with bilinear
interpolation, then made unsigned, so it is zero on the surface itself.
Plain amcl scores every endpoint inside a wall as a perfect hit, so a pose
shifted by up to the wall thickness (0.1 m here) scores as well as the truth;
measured against the surface, the field keeps a gradient there and sub-cell
precision everywhere.

A beam stops at the first surface it meets. An endpoint past the middle of a
wall, or just behind it, is nearest to the surface the beam could only reach
through the wall, so its distance says the pose fits; on 5 cm walls a wide hit
Gaussian then put the estimate about 2 cm ahead of the robot. Such endpoints
(the field's outward direction points along the beam) are scored instead by
how far past the surface facing the beam they lie, found by marching back
along the beam (`penetration`): a symmetric error, as a ray-cast model has.

Beam skipping (amcl's do_beamskip): a beam whose endpoint lies far from every
wall for most particles hit something the map does not have (a wishing well,
a person). Scored anyway, it pulls the estimate towards whichever wall makes
the well's face look like a wall: facing a well beside a wall, by about 5 cm.
Such beams are left out; if nearly all beams would be, the map and the scan
disagree as a whole (a lost filter) and every beam counts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from erazem_geometry.grid import OccupancyGrid


@dataclass(frozen=True)
class LaserModelConfig:
    """Sensor-model parameters (config/localiser.yaml documents each)."""

    z_hit: float = 0.5
    z_rand: float = 0.5
    sigma_hit: float = 0.15
    max_beams: int = 60
    max_distance: float = 2.0
    beam_weight: float = 1.0
    score_penetration: bool = True
    penetration_range: float = 0.2
    beam_skip: bool = True
    beam_skip_distance: float = 0.2
    beam_skip_threshold: float = 0.3
    beam_skip_error_threshold: float = 0.9

    def __post_init__(self) -> None:
        if self.sigma_hit <= 0.0 or self.max_beams < 2 or self.max_distance <= 0.0:
            raise ValueError("sigma_hit and max_distance must be positive and max_beams at least 2")
        if self.beam_skip_distance <= 0.0 or not (
            0.0 <= self.beam_skip_threshold <= 1.0 and 0.0 <= self.beam_skip_error_threshold <= 1.0
        ):
            raise ValueError(
                "beam_skip_distance must be positive, beam_skip_threshold and "
                "beam_skip_error_threshold shares in [0, 1]"
            )
        if self.penetration_range <= 0.0:
            raise ValueError("penetration_range must be positive")
        if self.z_hit < 0.0 or self.z_rand <= 0.0:
            raise ValueError(
                "z_hit must be >= 0 and z_rand > 0 (z_rand keeps every beam's likelihood positive)"
            )


@dataclass(frozen=True)
class Scan:
    """A laser scan reduced to what the model needs (laser frame: x forward, y left)."""

    ranges: np.ndarray
    angle_min: float
    angle_increment: float
    range_min: float
    range_max: float

    def blind_share(self) -> float:
        """The share of beams with no return because something stood nearer than range_min
        (NaN or below it); beams past range_max are not blind. 1.0 for an empty scan."""
        ranges = np.asarray(self.ranges, dtype=float)
        return float(np.mean(np.isnan(ranges) | (ranges < self.range_min))) if len(ranges) else 1.0

    def valid_beams(self, max_beams: int) -> tuple[np.ndarray, np.ndarray]:
        """(ranges, angles) of up to max_beams evenly spread usable beams."""
        ranges = np.asarray(self.ranges, dtype=float)
        angles = self.angle_min + self.angle_increment * np.arange(len(ranges))
        usable = np.isfinite(ranges) & (ranges >= self.range_min) & (ranges < self.range_max)
        ranges, angles = ranges[usable], angles[usable]
        if len(ranges) > max_beams:
            pick = np.linspace(0, len(ranges) - 1, max_beams).round().astype(int)
            ranges, angles = ranges[pick], angles[pick]
        return ranges, angles


class LikelihoodField:
    """Per-particle scan log-likelihoods against a static map."""

    def __init__(self, grid: OccupancyGrid, config: LaserModelConfig):
        self.grid = grid
        self.config = config
        self.signed_distance = np.clip(
            signed_surface_distance(grid), -config.max_distance, config.max_distance
        )
        self.outward_x, self.outward_y = outward_directions(grid, self.signed_distance)

    def distance_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Bilinearly interpolated surface distance at world points (max_distance off the map)."""
        return np.abs(self.signed_at(x, y))

    def signed_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Bilinearly interpolated signed surface distance (negative inside walls)."""
        return self._signed_at_cells(*self.grid.world_to_cell_fraction(x, y))

    def _signed_at_cells(self, row: np.ndarray, col: np.ndarray) -> np.ndarray:
        coords = np.stack([np.ravel(row), np.ravel(col)])
        d = ndimage.map_coordinates(
            self.signed_distance, coords, order=1, mode="constant", cval=self.config.max_distance
        )
        return d.reshape(np.shape(row))

    def endpoints(self, particles: np.ndarray, laser_pose: tuple[float, float, float], ranges, angles):
        """World (x, y) of every beam endpoint, arrays of shape particles x beams."""
        ex, ey, _, _ = self.beam_ends(particles, laser_pose, ranges, angles)
        return ex, ey

    def beam_ends(self, particles: np.ndarray, laser_pose: tuple[float, float, float], ranges, angles):
        """(x, y, direction x, direction y) of every beam's end in the world, particles x beams."""
        lx, ly, lyaw = laser_pose
        cos_p, sin_p = np.cos(particles[:, 2:3]), np.sin(particles[:, 2:3])
        sensor_x = particles[:, 0:1] + cos_p * lx - sin_p * ly
        sensor_y = particles[:, 1:2] + sin_p * lx + cos_p * ly
        beam_yaw = particles[:, 2:3] + lyaw + np.asarray(angles)[None, :]
        ranges = np.asarray(ranges)[None, :]
        dir_x, dir_y = np.cos(beam_yaw), np.sin(beam_yaw)
        return sensor_x + ranges * dir_x, sensor_y + ranges * dir_y, dir_x, dir_y

    def log_likelihood(
        self, particles: np.ndarray, scan: Scan, laser_pose: tuple[float, float, float]
    ) -> tuple[np.ndarray, np.ndarray, int]:
        """(sum of log beam likelihoods * beam_weight, geometric-mean beam likelihood, beams used)."""
        cfg = self.config
        ranges, angles = scan.valid_beams(cfg.max_beams)
        n = len(particles)
        if len(ranges) == 0:
            return np.zeros(n), np.ones(n), 0
        ex, ey, dir_x, dir_y = self.beam_ends(particles, laser_pose, ranges, angles)
        row, col = self.grid.world_to_cell_fraction(ex, ey)
        d = np.abs(self._signed_at_cells(row, col))
        if cfg.score_penetration:
            behind = (d < cfg.penetration_range) & (self._outward_along(row, col, dir_x, dir_y) > 0.0)
            if behind.any():
                reach = np.broadcast_to(np.asarray(ranges)[None, :], d.shape)[behind]
                d[behind] = self.penetration(ex[behind], ey[behind], dir_x[behind], dir_y[behind], reach)
        gauss = np.exp(-0.5 * (d / cfg.sigma_hit) ** 2)
        beam_p = cfg.z_hit * gauss + cfg.z_rand / scan.range_max
        log_p = np.log(beam_p)
        if cfg.beam_skip:
            log_p = log_p[:, self.mapped_beams(d)]
        total = log_p.sum(axis=1)
        used = log_p.shape[1]
        return cfg.beam_weight * total, np.exp(total / used), used

    def _outward_along(
        self, row: np.ndarray, col: np.ndarray, dir_x: np.ndarray, dir_y: np.ndarray
    ) -> np.ndarray:
        """The outward direction of the cell nearest each beam end dotted with the beam's
        direction: positive where the nearest wall surface faces away from the beam.

        A beam stops at the first surface it meets, which faces the sensor. An end past the
        middle of a wall, or just behind it, lies nearest to a surface the beam could only
        have reached by passing through the wall; scored by its distance, a pose shifted
        forward by a thin wall's thickness would fit as well as the truth.
        """
        rows, cols = self.signed_distance.shape
        r = np.clip(np.rint(row).astype(np.int64), 0, rows - 1)
        c = np.clip(np.rint(col).astype(np.int64), 0, cols - 1)
        return self.outward_x[r, c] * dir_x + self.outward_y[r, c] * dir_y

    def penetration(
        self,
        x: np.ndarray,
        y: np.ndarray,
        dir_x: np.ndarray,
        dir_y: np.ndarray,
        reach: np.ndarray,
        steps: int = 8,
    ) -> np.ndarray:
        """How far past the first surface facing the beam each end lies (m), marching back
        along the beam (unit dir_x, dir_y): each step is the distance to the nearest surface (it
        cannot cross one), at least half a cell, until the point's nearest surface faces the
        beam; then that surface's signed distance finishes the sum. max_distance when no such
        surface is found within `steps` steps or the beam's length (`reach`, m).
        """
        travelled = np.zeros(np.shape(x))
        result = np.full(np.shape(x), self.config.max_distance)
        open_ = np.arange(len(travelled))
        px, py = np.array(x, dtype=float), np.array(y, dtype=float)
        min_step = 0.5 * self.grid.resolution
        for _ in range(steps):
            row, col = self.grid.world_to_cell_fraction(px[open_], py[open_])
            sd = self._signed_at_cells(row, col)
            facing = self._outward_along(row, col, dir_x[open_], dir_y[open_]) <= 0.0
            done = open_[facing]
            result[done] = travelled[done] - sd[facing]
            step = np.maximum(np.abs(sd[~facing]), min_step)
            going = open_[~facing]
            within = travelled[going] + step < reach[going]
            open_, step = going[within], step[within]
            if len(open_) == 0:
                break
            px[open_] -= step * dir_x[open_]
            py[open_] -= step * dir_y[open_]
            travelled[open_] += step
        return np.minimum(np.abs(result), self.config.max_distance)

    def mapped_beams(self, distances: np.ndarray) -> np.ndarray:
        """Mask of the beams that enough particles put near a wall (particles x beams distances).

        All beams when fewer than 1 - beam_skip_error_threshold of them would stay.
        """
        cfg = self.config
        agreeing = (distances < cfg.beam_skip_distance).mean(axis=0)
        keep = agreeing >= cfg.beam_skip_threshold
        if keep.mean() < 1.0 - cfg.beam_skip_error_threshold or not keep.any():
            return np.ones_like(keep)
        return keep


def signed_surface_distance(grid: OccupancyGrid) -> np.ndarray:
    """Metres from each cell centre to the nearest wall surface: positive outside walls, negative inside."""
    walls = grid.occupied_mask
    if not walls.any():
        return np.full(walls.shape, np.inf)
    half = 0.5 * grid.resolution
    outside = grid.wall_distance - half
    inside = ndimage.distance_transform_edt(walls) * grid.resolution - half
    return np.where(walls, -inside, outside)


def outward_directions(grid: OccupancyGrid, signed_distance: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per cell, the world direction (x, y) away from the nearest wall surface: the signed
    distance's gradient, central differences, zero on ridges and where the field is capped."""
    along_rows, along_cols = np.gradient(signed_distance)
    c, s = math.cos(grid.origin_yaw), math.sin(grid.origin_yaw)
    return c * along_cols - s * along_rows, s * along_cols + c * along_rows


def free_space_sampler(grid: OccupancyGrid, rng: np.random.Generator, min_clearance: float):
    """A function n -> n x 3 poses drawn uniformly over cells with `min_clearance` room."""
    rows, cols = np.nonzero(grid.free_mask & (grid.obstacle_distance >= min_clearance))
    if len(rows) == 0:
        raise ValueError("the map has no free cell with the requested clearance for random particles")
    xs, ys = grid.cell_to_world(rows, cols)

    def sample(n: int) -> np.ndarray:
        pick = rng.integers(0, len(xs), n)
        jitter = (rng.random((n, 2)) - 0.5) * grid.resolution
        return np.column_stack(
            [xs[pick] + jitter[:, 0], ys[pick] + jitter[:, 1], rng.uniform(-math.pi, math.pi, n)]
        )

    return sample
