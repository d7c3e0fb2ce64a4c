"""Where the robot stands to use its arm (docs/movement.md), and which arm pose fits.

Toss-a-coin point: halfway between the well's approach point and its centre,
facing the well (the arm's toss pose reaches straight ahead). Pick-up-the-ring
point: halfway between the ring's approach point and the ring, turned 90 deg
to the left so that the robot's right side (where the arm reaches) faces the
ring. The halfway point is often too close: nearer than the arm's nearest
pose reaches (a ring hanging 12 cm in front of a bare wall), or where the
robot would touch something (a well of radius 0.12 m 0.30 m away touches the
0.18 m robot; a ring hangs over a cube against a wall). So the nearest point on
the same line (towards the approach point, or past it when that is nearer
than the arm reaches) that is within reach and where the
robot's disc keeps a margin from the static map and from every known well is
used. Beyond the arm's reach there is no point: a clear `ArmPointError`.

The brain sends a `fine_approach` to the returned pose and then `toss_coin` /
`pick_ring` with the object's position; the node then picks the arm pose
variant (near / normal / far) for the distance it actually stands at.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from erazem_geometry.grid import OccupancyGrid


class ArmPointError(ValueError):
    """No safe place on the approach line from which the arm reaches the object."""


@dataclass(frozen=True)
class ArmPointConfig:
    """Body sizes, margin and arm reach (config/movement.yaml documents each)."""

    robot_radius_m: float = 0.18
    well_radius_m: float = 0.12
    margin_m: float = 0.03
    search_step_m: float = 0.005
    coin_min_reach_m: float = (
        0.30  # nearest well centre ahead a toss pose reaches (config/arm.yaml toss_reach_m)
    )
    coin_max_reach_m: float = 0.45  # farthest well centre ahead the toss poses reach (far pose 0.40 + 0.05)
    ring_min_reach_m: float = 0.30  # nearest ring to the right a reach pose reaches (arm.yaml ring_reach_m)
    ring_max_reach_m: float = 0.43  # farthest ring to the right the reach poses get within 3 cm of


def is_safe(
    x: float, y: float, grid: OccupancyGrid, wells: Iterable[tuple[float, float]], config: ArmPointConfig
) -> bool:
    """Whether the robot's disc at (x, y) keeps `margin_m` from the static map and every well."""
    clearance = config.robot_radius_m + config.margin_m
    # cell-centre distances can overstate the true gap by up to a cell: allow for a whole one
    if not (grid.is_free(x, y) and grid.clearance(x, y) - grid.resolution >= clearance):
        return False
    keep_off = clearance + config.well_radius_m
    return all(math.hypot(x - wx, y - wy) >= keep_off for wx, wy in wells)


def safe_point_on_line(
    object_xy: tuple[float, float],
    approach_xy: tuple[float, float],
    grid: OccupancyGrid,
    wells: Iterable[tuple[float, float]],
    reach_m: tuple[float, float],
    config: ArmPointConfig,
) -> tuple[float, float]:
    """The halfway point object -> approach, or the nearest one towards the approach point that is
    within the arm's `reach_m` (nearest, farthest) and safe."""
    wells = list(wells)
    ox, oy = object_xy
    ax, ay = approach_xy
    length = math.hypot(ax - ox, ay - oy)
    if length < 1e-6:
        raise ArmPointError(f"approach point ({ax:.2f}, {ay:.2f}) lies on the object itself")
    ux, uy = (ax - ox) / length, (ay - oy) / length
    distance = max(0.5 * length, reach_m[0])
    farthest = reach_m[1]  # beyond the approach point too, when that is nearer than the arm reaches
    while distance <= farthest + 1e-9:
        x, y = ox + ux * distance, oy + uy * distance
        if is_safe(x, y, grid, wells, config):
            return x, y
        distance += config.search_step_m
    raise ArmPointError(
        f"no point between {max(0.5 * length, reach_m[0]):.2f} and {farthest:.2f} m from the object at "
        f"({ox:.2f}, {oy:.2f}) on the line to its approach point ({ax:.2f}, {ay:.2f}) keeps "
        f"{config.margin_m:.2f} m from walls and wells"
    )


def toss_coin_point(
    well_xy: tuple[float, float],
    approach_pose: tuple[float, float, float],
    grid: OccupancyGrid,
    wells: Iterable[tuple[float, float]],
    config: ArmPointConfig = ArmPointConfig(),
) -> tuple[float, float, float]:
    """(x, y, yaw) facing the well from where the toss pose puts the tip over its opening."""
    wells = [*wells, well_xy]  # the well itself, whether or not the caller listed it
    reach = (config.coin_min_reach_m, config.coin_max_reach_m)
    x, y = safe_point_on_line(well_xy, approach_pose[:2], grid, wells, reach, config)
    return x, y, math.atan2(well_xy[1] - y, well_xy[0] - x)


def pick_ring_point(
    ring_xy: tuple[float, float],
    approach_pose: tuple[float, float, float],
    grid: OccupancyGrid,
    wells: Iterable[tuple[float, float]],
    config: ArmPointConfig = ArmPointConfig(),
) -> tuple[float, float, float]:
    """(x, y, yaw) with the ring straight off the robot's right side, where the arm reaches."""
    reach = (config.ring_min_reach_m, config.ring_max_reach_m)
    x, y = safe_point_on_line(ring_xy, approach_pose[:2], grid, wells, reach, config)
    facing = math.atan2(ring_xy[1] - y, ring_xy[0] - x)
    return x, y, math.remainder(facing + math.pi / 2, math.tau)


def object_in_robot_frame(
    robot_pose: tuple[float, float, float], object_xy: tuple[float, float]
) -> tuple[float, float]:
    """(ahead, left) of the object from the robot's centre, in metres."""
    x, y, yaw = robot_pose
    dx, dy = object_xy[0] - x, object_xy[1] - y
    return math.cos(yaw) * dx + math.sin(yaw) * dy, -math.sin(yaw) * dx + math.cos(yaw) * dy


def choose_arm_pose(
    reach_m: float, variants: Mapping[str, float], offset_m: float, tolerance_m: float
) -> tuple[str, float]:
    """The variant whose reach is nearest `reach_m`, and the tip's predicted miss.

    `variants` maps pose names to how far the tip reaches along the arm's
    direction; `offset_m` is the object's offset across that direction.
    Raises ArmPointError when even the best variant misses by more than
    `tolerance_m` (the robot stands too far off; approach again).
    """
    if not variants:
        raise ArmPointError("no arm pose variants configured")
    name = min(variants, key=lambda n: abs(variants[n] - reach_m))
    miss = math.hypot(variants[name] - reach_m, offset_m)
    if miss > tolerance_m:
        raise ArmPointError(
            f"object {reach_m:.3f} m along and {offset_m:+.3f} m across the arm's direction: "
            f"the nearest pose '{name}' ({variants[name]:.2f} m) would miss it by {miss:.3f} m"
        )
    return name, miss
