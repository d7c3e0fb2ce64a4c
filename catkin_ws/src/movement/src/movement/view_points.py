"""Where the robot stands to see an object whole: far enough that it fits the camera's view.

The approach point of a ring (0.45 m out from its wall) is too close for the
camera to see it: the optical centre is 0.35 m up, the ring 0.8 m, and the
Kinect sees only 23 deg above its axis. The viewing point lies on the same
line as the approach point (object -> approach, extended outwards), at the
nearest distance where the object's height is inside the vertical view with a
margin, and where the robot's disc keeps its margin from walls and wells
(movement.arm_points' test). A low object (a well) is in view from anywhere, but
no nearer than `min_distance_m`: from its approach point, 0.6 m out, its surface
is inside the depth camera's 0.45 m blind range and the detector sees nothing
(bench_detectability: no well detected at 0.6 m, every one at 0.9 m; gen_1023
forgot a well as moved after watching it from 0.56 m). In a corner that line
runs along the side wall, too near it all the way out (a ring 21 cm from it:
the robot needs 26 cm), so lines turned away from the approach direction, a
step at a time up to `max_turn_rad` either way, are tried next: the camera
sees the object from a little aside.

The camera must also see the object: the line from the optical centre to the
object may not cross a wall or unknown space on the map, but for the last
`sight_margin_m` before the object (a ring hangs in front of its block). Walls
are 0.6 m high and rings 0.8 m up, but the camera looks up from 0.35 m and a
wall 0.3 m from it still hides a ring 1.4 m away (gen_1001: a viewing point
behind the corridor's wall, from which nothing was seen, and the true ring was
forgotten as moved). The turned lines go up to 60 deg: the ring detector reads
a hollow seen up to about 65 deg off its axis.

Geometry cannot know which way a ring's hole faces. Where the viewing point
does not see it, `seen_from_view` goes back to where the camera did: of the
places the base stood when the detector saw it, the nearest to the robot that is
safe. No line of sight is asked of them: they are evidence, and the camera sees
a ring over a wall from the room behind it (gen_1036: a ring whose hole faces
its stub wall 0.5 m off, read only from behind that wall, along its axis).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

from erazem_geometry.grid import OccupancyGrid
from movement.arm_points import ArmPointConfig, ArmPointError, is_safe


@dataclass(frozen=True)
class ViewConfig:
    """The camera as mounted, and how much of the view the object may use."""

    camera_height_m: float = 0.35  # optical centre above the floor
    camera_forward_m: float = 0.10  # optical centre ahead of the base's centre
    half_vertical_fov_rad: float = math.radians(23.4)
    fov_margin: float = 0.8  # the object's centre within this fraction of the half view
    max_extra_m: float = 1.5  # search this far past the needed distance for a safe point
    turn_step_rad: float = math.radians(15.0)  # lines turned off the approach direction by this step
    max_turn_rad: float = math.radians(60.0)  # and at most this far, when the straight line has no free point
    sight_margin_m: float = 0.25  # the line of sight may cross the map this near the object (its block)
    min_distance_m: float = 0.9  # base centre to object: nearer, a well is inside the depth's blind range


def viewing_distance(object_z: float, config: ViewConfig) -> float:
    """Distance (base centre to object, m) at which an object at height `object_z` is in view."""
    rise = abs(object_z - config.camera_height_m)
    return rise / math.tan(config.fov_margin * config.half_vertical_fov_rad) + config.camera_forward_m


def viewing_point(
    object_xyz: tuple[float, float, float],
    approach_pose: tuple[float, float, float],
    grid: OccupancyGrid,
    wells: Iterable[tuple[float, float]],
    config: ViewConfig = ViewConfig(),
    body: ArmPointConfig | None = None,
) -> tuple[float, float, float]:
    """(x, y, yaw) facing the object from where the camera sees it; ArmPointError when none is free.

    `body` gives the robot's radius and margin (movement.arm_points' defaults if None)."""
    body = body or ArmPointConfig()
    wells = list(wells)
    ox, oy, oz = object_xyz
    ax, ay = approach_pose[:2]
    length = math.hypot(ax - ox, ay - oy)
    if length < 1e-6:
        raise ArmPointError(f"approach point ({ax:.2f}, {ay:.2f}) lies on the object itself")
    outward = math.atan2(ay - oy, ax - ox)
    needed = max(length, viewing_distance(oz, config), config.min_distance_m)
    for turn in _turns(config):
        ux, uy = math.cos(outward + turn), math.sin(outward + turn)
        distance = needed
        while distance <= needed + config.max_extra_m + 1e-9:
            x, y = ox + ux * distance, oy + uy * distance
            if is_safe(x, y, grid, wells, body) and sees(grid, (x, y), (ox, oy), config):
                return x, y, math.atan2(oy - y, ox - x)
            distance += 2.0 * grid.resolution
    raise ArmPointError(
        f"no free point {needed:.2f} to {needed + config.max_extra_m:.2f} m out from the object at "
        f"({ox:.2f}, {oy:.2f}, {oz:.2f}) along its approach direction or up to "
        f"{math.degrees(config.max_turn_rad):.0f} deg off it, from which the camera sees it"
    )


def seen_from_view(
    object_xy: tuple[float, float],
    positions: Iterable[tuple[float, float]],
    robot_xy: tuple[float, float],
    grid: OccupancyGrid,
    wells: Iterable[tuple[float, float]],
    body: ArmPointConfig | None = None,
    besides: tuple[float, float] | None = None,
    min_separation_m: float = 0.3,
    min_distance_m: float = 0.0,
) -> tuple[float, float, float]:
    """(x, y, yaw) facing the object from one of `positions` (where the camera saw it from): the
    nearest to `robot_xy` that is safe for the robot's disc, lies over `min_separation_m` from
    `besides` (a view already tried) and at least `min_distance_m` from the object (nearer, a
    ring 0.8 m up is at the edge of the vertical view, and the robot stops up to 8 cm short of a
    goal: gen_1076's look from 1.41 m saw nothing, and the ring was forgotten as moved);
    ArmPointError when none does."""
    body = body or ArmPointConfig()
    wells = list(wells)
    ox, oy = object_xy
    fit = [
        (x, y)
        for x, y in positions
        if (besides is None or math.hypot(x - besides[0], y - besides[1]) > min_separation_m)
        and math.hypot(x - ox, y - oy) >= min_distance_m
        and is_safe(x, y, grid, wells, body)
    ]
    if not fit:
        raise ArmPointError(
            f"none of the places the camera saw the object at ({ox:.2f}, {oy:.2f}) from is free,"
            f" at least {min_distance_m:.2f} m from it and over {min_separation_m:.2f} m from the view"
            " already tried"
        )
    x, y = min(fit, key=lambda p: math.hypot(p[0] - robot_xy[0], p[1] - robot_xy[1]))
    return x, y, math.atan2(oy - y, ox - x)


def sees(
    grid: OccupancyGrid, base_xy: tuple[float, float], object_xy: tuple[float, float], config: ViewConfig
) -> bool:
    """Whether the camera of a robot at `base_xy`, facing the object, has a clear line to it on
    the map (free cells all the way but the last `sight_margin_m`)."""
    bx, by = base_xy
    ox, oy = object_xy
    distance = math.hypot(ox - bx, oy - by)
    if distance <= config.camera_forward_m + config.sight_margin_m:
        return True
    ux, uy = (ox - bx) / distance, (oy - by) / distance
    cx, cy = bx + ux * config.camera_forward_m, by + uy * config.camera_forward_m
    ex, ey = ox - ux * config.sight_margin_m, oy - uy * config.sight_margin_m
    return grid.segment_is_free(cx, cy, ex, ey)


def _turns(config: ViewConfig) -> list[float]:
    """0, then +-step, +-2 step, ... up to max_turn_rad (rad): the lines tried, straight out first."""
    steps = (
        int(math.floor(config.max_turn_rad / config.turn_step_rad + 1e-9)) if config.turn_step_rad > 0 else 0
    )
    return [0.0] + [sign * k * config.turn_step_rad for k in range(1, steps + 1) for sign in (1.0, -1.0)]
