"""Where the robot stands to use its arm (docs/movement.md), and which arm pose fits.

The toss pose reaches straight ahead (tip over a well 0.30-0.45 m ahead); the reach
poses reach off the robot's right side (a ring 0.30-0.43 m to the right). So the robot
may stand anywhere on a ring of those radii around the object: for a well in any
direction (the coin drops from above), for a ring within `ring_max_off_axis_deg` of
its hole axis (the line to its approach point, which the ring detector puts on the
axis), so that the hook enters the hole. Every such place, in `direction_step_deg` and
`search_step_m` steps, is a candidate when the robot's disc there keeps `margin_m` from
the static map (walls, blocks, cubes) and from every known well, and when the straight
line from the object's approach point to it is free for the fine approach that drives
it. Of the candidates the cheapest is taken (`stand_cost`): metres to drive from the
approach point, metres off the arm's best reach (its middle pose: the smallest
predicted tip miss), and clearance short of `comfortable_clearance_m` from everything
but the object itself (how near it is, is the reach's part), each weighted.
The student system stood halfway to the object on one line and missed where that line
was cramped (a ring beside a block in a corner, a well near a block). With no
candidate there is no point: an `ArmPointError` that counts what blocked the places
tried (the static map, which well, the line from the approach point).

A miss is information: the stands the arm already failed from (`tried`, each as its
bearing and distance from the object) rank after every other candidate within
`retry_min_turn_deg` and `retry_min_step_m` of them, so the next try comes from another
direction or distance (another arm pose), and the same stand again only when no other fits.

An approach point the robot cannot reach is moved (`approach_on_the_robots_side`): the detector
puts it on the side the object was seen from, and a well seen through a door from the next room
may shut that door for the robot now on the other side (gen_1077: the approach point 0.6 m away
behind a wall, three tries of five recoveries each, the mission FAILED). The region the robot can
drive to is worked out on the static map with every known well (erazem_geometry.grid.roomy_region,
the planner's room); the approach moves round the object, to the direction nearest the detector's
that lies in it (a well from any side; a ring only from the far end of its hole axis).

The brain sends a `fine_approach` to the returned pose and then `toss_coin` /
`pick_ring` with the object's position; the node then picks the arm pose
variant (near / normal / far) for the distance it actually stands at.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from erazem_geometry.grid import OccupancyGrid, roomy_region
from movement.fine_approach import FineApproachConfig, line_blocked_reason


class ArmPointError(ValueError):
    """No safe place from which the arm reaches the object."""


@dataclass(frozen=True)
class ArmPointConfig:
    """Body sizes, margin, arm reach and the stand's cost (the brain's config/brain.yaml arm_points
    documents each)."""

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
    coin_best_reach_m: float = 0.35  # the middle toss pose (toss_coin)
    ring_best_reach_m: float = 0.35  # the middle reach pose (reach_ring_right)
    direction_step_deg: float = 10.0  # directions tried around the object
    ring_max_off_axis_deg: float = 45.0  # a ring is reached within this of its hole axis
    coin_max_off_axis_deg: float = 180.0  # a well from any direction (the coin drops from above)
    drive_cost_per_m: float = 1.0  # cost of each metre from the approach point to the stand
    reach_cost_per_m: float = 2.0  # ... of each metre off the arm's best reach
    clearance_cost_per_m: float = 4.0  # ... of each metre of clearance short of the comfortable one
    comfortable_clearance_m: float = 0.08  # clearance beyond margin_m that costs nothing
    retry_min_turn_deg: float = 20.0  # after a miss the next stand turns at least this around the object
    retry_min_step_m: float = 0.03  # ... or stands at least this nearer or farther
    reach_wall_room_m: float = 0.23  # room from walls the planner keeps (robot_radius + footprint_padding)
    reach_well_room_m: float = 0.55  # ... from a well's centre (gen_1077: 0.605 m to a jamb shut a door)
    reach_extra_distances_m: tuple[float, ...] = (0.0, 0.1, 0.2)  # farther than the approach point tried


def is_safe(
    x: float, y: float, grid: OccupancyGrid, wells: Iterable[tuple[float, float]], config: ArmPointConfig
) -> bool:
    """Whether the robot's disc at (x, y) keeps `margin_m` from the static map and every well."""
    return spare_clearance(x, y, grid, wells, config)[0] >= 0.0


def spare_clearance(
    x: float, y: float, grid: OccupancyGrid, wells: Iterable[tuple[float, float]], config: ArmPointConfig
) -> tuple[float, str]:
    """(metres of room beyond margin_m at (x, y), what is nearest: 'the static map' or a well).

    Negative room means the disc does not keep the margin there."""
    clearance = config.robot_radius_m + config.margin_m
    # cell-centre distances can overstate the true gap by up to a cell: allow for a whole one
    room = grid.clearance(x, y) - grid.resolution - clearance if grid.is_free(x, y) else -math.inf
    nearest = "the static map (walls, blocks, cubes)"
    keep_off = clearance + config.well_radius_m
    for wx, wy in wells:
        gap = math.hypot(x - wx, y - wy) - keep_off
        if gap < room:
            room, nearest = gap, f"the well at ({wx:.2f}, {wy:.2f})"
    return room, nearest


def stand_cost(drive_m: float, off_best_reach_m: float, spare_m: float, config: ArmPointConfig) -> float:
    """The stated cost of a stand: drive, arm pose away from its best, clearance short of comfortable."""
    return (
        config.drive_cost_per_m * drive_m
        + config.reach_cost_per_m * abs(off_best_reach_m)
        + config.clearance_cost_per_m * max(0.0, config.comfortable_clearance_m - spare_m)
    )


Stand = tuple[float, float]
"""A stand as seen from the object: (bearing in rad from the object to the stand, distance in m)."""


def stand_around(object_xy: tuple[float, float], stand_xy: tuple[float, float]) -> Stand:
    """Where `stand_xy` lies around the object: its bearing from the object and its distance."""
    dx, dy = stand_xy[0] - object_xy[0], stand_xy[1] - object_xy[1]
    return math.atan2(dy, dx), math.hypot(dx, dy)


def like_a_tried_stand(stand: Stand, tried: Sequence[Stand], config: ArmPointConfig) -> bool:
    """Whether `stand` is within `retry_min_turn_deg` and `retry_min_step_m` of one already tried."""
    return any(
        abs(math.degrees(math.remainder(stand[0] - bearing, math.tau))) < config.retry_min_turn_deg
        and abs(stand[1] - distance) < config.retry_min_step_m
        for bearing, distance in tried
    )


def offsets_around(max_off_axis_deg: float, step_deg: float) -> list[float]:
    """Directions off an object's axis (deg), every `step_deg` up to `max_off_axis_deg` either way,
    nearest the axis first: the directions a stand or an approach point is tried in."""
    steps = int(min(max_off_axis_deg, 180.0) // step_deg)
    turns = [sign * k * step_deg for k in range(steps + 1) for sign in (1, -1)]
    return sorted({math.remainder(turn, 360.0) for turn in turns}, key=abs)


def best_stand(
    object_xy: tuple[float, float],
    approach_xy: tuple[float, float],
    grid: OccupancyGrid,
    wells: Iterable[tuple[float, float]],
    reach_m: tuple[float, float],
    best_reach_m: float,
    max_off_axis_deg: float,
    config: ArmPointConfig,
    label: str = "the object",
    tried: Sequence[Stand] = (),
) -> tuple[float, float]:
    """The cheapest safe place `reach_m` (nearest, farthest) from the object, at most
    `max_off_axis_deg` off the line to its approach point, that a straight drive from the
    approach point reaches; places like a `tried` one (the arm failed there) only when no
    other qualifies."""
    wells = list(wells)
    others = [w for w in wells if math.dist(w, object_xy) > 1e-6]  # room from the well itself is reach
    ox, oy = object_xy
    ax, ay = approach_xy
    if math.hypot(ax - ox, ay - oy) < 1e-6:
        raise ArmPointError(f"approach point ({ax:.2f}, {ay:.2f}) lies on the object itself")
    axis = math.atan2(ay - oy, ax - ox)
    offsets = offsets_around(max_off_axis_deg, config.direction_step_deg)
    distances = np.arange(reach_m[0], reach_m[1] + 1e-9, config.search_step_m)
    drive = FineApproachConfig(robot_radius_m=config.robot_radius_m, well_radius_m=config.well_radius_m)
    blocked: Counter[str] = Counter()
    candidates: list[tuple[bool, float, float, float]] = []
    for offset in offsets:
        heading = axis + math.radians(offset)
        for distance in distances:
            x, y = ox + distance * math.cos(heading), oy + distance * math.sin(heading)
            spare, nearest = spare_clearance(x, y, grid, wells, config)
            if spare < 0.0:
                blocked[nearest] += 1
                continue
            room = spare_clearance(x, y, grid, others, config)[0] if len(others) < len(wells) else spare
            cost = stand_cost(math.hypot(x - ax, y - ay), distance - best_reach_m, room, config)
            candidates.append((like_a_tried_stand((heading, distance), tried, config), cost, x, y))
    best = None
    for _, cost, x, y in sorted(candidates):  # the line check is dearer: only until one passes
        if line_blocked_reason(grid, wells, (ax, ay), (x, y), drive) is None:
            best = (cost, x, y)
            break
        blocked["the straight line from the approach point"] += 1
    if best is None:
        around = (
            "in any direction"
            if max_off_axis_deg >= 180.0
            else f"within {max_off_axis_deg:.0f} deg of its axis"
        )
        causes = ", ".join(f"{n} by {what}" for what, n in blocked.most_common())
        raise ArmPointError(
            f"no place {reach_m[0]:.2f}-{reach_m[1]:.2f} m from {label} at ({ox:.2f}, {oy:.2f}) {around} "
            f"keeps {config.margin_m:.2f} m from walls, blocks and wells and is a straight drive from its "
            f"approach point ({ax:.2f}, {ay:.2f}): of {sum(blocked.values())} places, {causes}"
        )
    return best[1], best[2]


def toss_coin_point(
    well_xy: tuple[float, float],
    approach_pose: tuple[float, float, float],
    grid: OccupancyGrid,
    wells: Iterable[tuple[float, float]],
    config: ArmPointConfig = ArmPointConfig(),
    tried: Sequence[Stand] = (),
) -> tuple[float, float, float]:
    """(x, y, yaw) facing the well from where the toss pose puts the tip over its opening."""
    wells = [*wells, well_xy]  # the well itself, whether or not the caller listed it
    reach = (config.coin_min_reach_m, config.coin_max_reach_m)
    x, y = best_stand(
        well_xy,
        approach_pose[:2],
        grid,
        wells,
        reach,
        config.coin_best_reach_m,
        config.coin_max_off_axis_deg,
        config,
        "the well",
        tried,
    )
    return x, y, math.atan2(well_xy[1] - y, well_xy[0] - x)


def pick_ring_point(
    ring_xy: tuple[float, float],
    approach_pose: tuple[float, float, float],
    grid: OccupancyGrid,
    wells: Iterable[tuple[float, float]],
    config: ArmPointConfig = ArmPointConfig(),
    tried: Sequence[Stand] = (),
) -> tuple[float, float, float]:
    """(x, y, yaw) with the ring straight off the robot's right side, where the arm reaches."""
    reach = (config.ring_min_reach_m, config.ring_max_reach_m)
    x, y = best_stand(
        ring_xy,
        approach_pose[:2],
        grid,
        wells,
        reach,
        config.ring_best_reach_m,
        config.ring_max_off_axis_deg,
        config,
        "the ring",
        tried,
    )
    facing = math.atan2(ring_xy[1] - y, ring_xy[0] - x)
    return x, y, math.remainder(facing + math.pi / 2, math.tau)


def approach_on_the_robots_side(
    object_xy: tuple[float, float],
    approach_pose: tuple[float, float, float],
    robot_xy: tuple[float, float],
    grid: OccupancyGrid,
    wells: Iterable[tuple[float, float]],
    kind: str,
    config: ArmPointConfig = ArmPointConfig(),
) -> tuple[tuple[float, float, float], str]:
    """(approach pose, how it was chosen): `approach_pose` when the robot at `robot_xy` can drive
    there, else the pose facing the object in the reachable direction nearest the detector's, at
    its distance or up to reach_extra_distances_m farther, with the arm's margin from walls and
    wells. `kind` 'ring' allows only the far end of the hole axis. ArmPointError when no place is
    reachable (naming the robot's region) or the approach lies on the object."""
    wells = list(wells)
    ox, oy = object_xy
    ax, ay = approach_pose[:2]
    distance = math.hypot(ax - ox, ay - oy)
    if distance < 1e-6:
        raise ArmPointError(f"approach point ({ax:.2f}, {ay:.2f}) lies on the object itself")
    region = roomy_region(grid, robot_xy, config.reach_wall_room_m, wells, config.reach_well_room_m)
    if not region.any():
        raise ArmPointError(
            f"the robot at ({robot_xy[0]:.2f}, {robot_xy[1]:.2f}) has no room to drive anywhere"
        )

    def reachable(x: float, y: float) -> bool:
        row, col = grid.world_to_cell(x, y)
        return bool(grid.in_bounds(row, col) and region[row, col])

    if reachable(ax, ay):
        return approach_pose, "as detected"
    axis = math.atan2(ay - oy, ax - ox)
    if kind == "ring":
        offsets = [180.0]
    else:  # the detector's own direction is the one that cannot be reached
        offsets = [offset for offset in offsets_around(180.0, config.direction_step_deg) if offset != 0.0]
    for offset in offsets:
        heading = axis + math.radians(offset)
        for extra in config.reach_extra_distances_m:
            x, y = ox + (distance + extra) * math.cos(heading), oy + (distance + extra) * math.sin(heading)
            if reachable(x, y) and is_safe(x, y, grid, wells, config):
                yaw = math.atan2(oy - y, ox - x)
                return (x, y, yaw), (
                    f"the approach point ({ax:.2f}, {ay:.2f}) cannot be reached from the robot's side; "
                    f"approaching from {offset:+.0f} deg round the {kind} instead"
                )
    around = "the far end of its hole axis" if kind == "ring" else "any direction"
    raise ArmPointError(
        f"the {kind} at ({ox:.2f}, {oy:.2f}) cannot be approached from the robot's side: its approach point "
        f"({ax:.2f}, {ay:.2f}) and {around} lie outside the region the robot at "
        f"({robot_xy[0]:.2f}, {robot_xy[1]:.2f}) can drive to"
    )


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
