"""Smart exploration: goals from the shape of the static map (docs/movement.md).

Hard-coded goals do not carry over to a new apartment, so the goals come from
the map itself:

1. contrast: a binary image, obstacle (wall or unknown) = 1, free = 0;
2. morphological closing of the obstacles with a disc of the robot's radius,
   which rounds off the corners and gaps the round robot cannot enter;
3. crop to the mapped content (plus a border);
4. Harris corners with non-maximum suppression: wall corners and wall ends;
5. Delaunay triangulation of the corners; the triangles' circumcentres are as
   far from their corners as possible, so those in free space are good,
   evenly spread viewpoints (they are the Voronoi vertices of the corners);
6. hierarchical clustering merges circumcentres closer than a minimum
   distance into their mean;
7. goals too close to walls are pushed away from them (dropped when that
   fails), and only goals the robot can drive to are kept;
8. goals are added greedily where the floor is not yet in line of sight of
   any goal within the camera's range, until the coverage target is met;
   then where wall surface is seen from no goal closely and squarely enough
   to detect a face or ring on it (between detect_min_range and
   detect_max_range, within detect_max_incidence_deg of its normal);
9. the visiting order is the one that finds soonest (`movement.search_order`:
   each goal weighted by the wall fronts and floor it is the one to look at,
   the weighted sum of the times it is done made small), from the shortest
   tour by path (nearest neighbour, 2-opt) and a greedy one;
10. each goal gets a heading toward the most wall surface (where faces and
    rings hang) that no earlier goal has looked at;
11. and a look-around: every wall front some goal can detect belongs to the
    goal that sees it nearest its normal, and a goal turns left from the
    start of the smallest arc holding its own fronts through that arc
    (`look_arcs`), instead of a full turn.

`grid_baseline_goals` is the naive alternative the benchmark compares with:
a 1 m lattice of free spots, visited nearest-first.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import cv2
import numpy as np
from scipy import ndimage, signal
from scipy.cluster.hierarchy import fcluster, linkage
from scipy.spatial import Delaunay, QhullError
from skimage.graph import MCP_Geometric

from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.walls import push_off_walls, surface_mask
from movement.coverage import (
    cast_fan,
    detectable_wall_fronts,
    fan_angles,
    free_side_normals,
    reachable_free_cells,
    visible_cells,
    wall_fronts,
)
from movement.search_order import search_order


@dataclass(frozen=True)
class ExplorationConfig:
    """Smart exploration parameters (config/exploration.yaml documents each)."""

    robot_radius: float = 0.18
    goal_margin: float = 0.12
    passage_clearance: float = 0.21
    crop_border: float = 0.5
    harris_blur_sigma: float = 1.0
    harris_block_size: int = 3
    harris_aperture: int = 3
    harris_k: float = 0.04
    harris_threshold: float = 0.02
    nms_window: float = 0.25
    min_goal_distance: float = 0.9
    max_push: float = 0.6
    view_range: float = 2.5
    coverage_target: float = 0.99
    candidate_spacing: float = 0.25
    max_extra_goals: int = 30
    two_opt_passes: int = 20
    camera_fov: float = 1.0472
    camera_min_range: float = 0.45
    min_new_wall_cells: int = 8
    heading_count: int = 72
    lookahead: float = 0.35
    drive_view_spacing: float = 0.3
    detect_min_range: float = 0.6
    detect_max_range: float = 2.5
    detect_max_incidence_deg: float = 50.0
    wall_goal_min_distance: float = 0.2
    wall_goal_clearance: float = 0.28
    facing_distances: tuple[float, ...] = (0.65, 0.9, 1.3)
    max_wall_goals: int = 12
    wall_goal_min_cells: int = 5
    tour_for: str = "finding"
    search_drive_mps: float = 0.25
    search_look_rps: float = 0.6
    search_stop_s: float = 2.0
    search_floor_weight: float = 0.5
    well_detect_min_range: float = 0.9
    well_detect_max_range: float = 2.5

    def __post_init__(self) -> None:
        if self.robot_radius <= 0.0 or self.goal_margin < 0.0 or self.passage_clearance < self.robot_radius:
            raise ValueError("need robot_radius > 0, goal_margin >= 0 and passage_clearance >= robot_radius")
        if self.min_goal_distance <= 0.0 or self.view_range <= self.camera_min_range:
            raise ValueError("need min_goal_distance > 0 and view_range > camera_min_range")
        if not 0.0 < self.coverage_target <= 1.0 or not 0.0 < self.camera_fov <= math.pi:
            raise ValueError("need 0 < coverage_target <= 1 and 0 < camera_fov <= pi")
        if (
            not 0.0 <= self.detect_min_range < self.detect_max_range
            or not 0.0 < self.detect_max_incidence_deg <= 90.0
        ):
            raise ValueError(
                "need 0 <= detect_min_range < detect_max_range and 0 < detect_max_incidence_deg <= 90"
            )
        if self.tour_for not in ("finding", "length"):
            raise ValueError(f"tour_for must be 'finding' or 'length', got {self.tour_for!r}")
        if self.search_drive_mps <= 0.0 or self.search_look_rps <= 0.0 or self.search_stop_s < 0.0:
            raise ValueError("need search_drive_mps > 0, search_look_rps > 0 and search_stop_s >= 0")

    @property
    def goal_clearance(self) -> float:
        """Least distance from a goal to the nearest wall or unknown cell."""
        return self.robot_radius + self.goal_margin


@dataclass(frozen=True)
class ExplorationGoal:
    """A pose to visit: position in the map frame and the heading to look in (radians)."""

    x: float
    y: float
    yaw: float
    turn: float = 2.0 * math.pi  # radians to turn left from yaw on arrival to detect what this goal owns


@dataclass
class ExplorationPlan:
    """The goals and every intermediate step (for pictures, markers and tests)."""

    goals: list[ExplorationGoal]
    corners: np.ndarray  # K x 2 world points found by Harris + NMS
    triangles: np.ndarray  # T x 3 indices into corners (Delaunay)
    circumcentres: np.ndarray  # M x 2 circumcentres that lie in reachable free space
    clustered: np.ndarray  # goals from the map's shape (after clustering and pushing), before coverage goals
    added: np.ndarray  # goals added for coverage
    tour_length: float  # metres through reachable space from the start over all goals in order
    path_lengths: np.ndarray  # (N+1) x (N+1) metres between the start (index 0) and the goals in tour order
    wall_added: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # goals added to detect on walls


# ---- map image steps -------------------------------------------------------
def closed_obstacles(grid: OccupancyGrid, robot_radius: float) -> np.ndarray:
    """Obstacle mask (walls and unknown) after closing with the robot's disc: corners it cannot enter filled."""
    radius = max(1, int(round(robot_radius / grid.resolution)))
    disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))
    obstacles = (~grid.free_mask).astype(np.uint8)
    padded = cv2.copyMakeBorder(obstacles, radius, radius, radius, radius, cv2.BORDER_CONSTANT, value=1)
    closed = cv2.morphologyEx(padded, cv2.MORPH_CLOSE, disc)
    return closed[radius:-radius, radius:-radius].astype(bool)


def content_box(grid: OccupancyGrid, border: float) -> tuple[int, int, int, int]:
    """(row0, row1, col0, col1) of the free cells' bounding box grown by `border` metres."""
    rows, cols = np.nonzero(grid.free_mask)
    if len(rows) == 0:
        raise ValueError("the map has no free cell to explore")
    pad = int(math.ceil(border / grid.resolution))
    return (
        max(0, rows.min() - pad),
        min(grid.height, rows.max() + pad + 1),
        max(0, cols.min() - pad),
        min(grid.width, cols.max() + pad + 1),
    )


def harris_corners(grid: OccupancyGrid, config: ExplorationConfig) -> np.ndarray:
    """World (x, y) of the corners and wall ends of the closed, cropped map (Harris + NMS)."""
    row0, row1, col0, col1 = content_box(grid, config.crop_border)
    image = closed_obstacles(grid, config.robot_radius)[row0:row1, col0:col1].astype(np.float32)
    image = cv2.GaussianBlur(image, (0, 0), config.harris_blur_sigma)
    response = cv2.cornerHarris(image, config.harris_block_size, config.harris_aperture, config.harris_k)
    peak = float(response.max())
    if peak <= 0.0:
        return np.zeros((0, 2))
    window = max(3, int(round(config.nms_window / grid.resolution)) | 1)
    is_peak = (response == ndimage.maximum_filter(response, size=window)) & (
        response > config.harris_threshold * peak
    )
    rows, cols = np.nonzero(is_peak)
    xs, ys = grid.cell_to_world(rows + row0, cols + col0)
    return np.column_stack([xs, ys])


def circumcentres(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Centres of the triangles' circumcircles (T x 2); degenerate triangles give NaN."""
    a, b, c = points[triangles[:, 0]], points[triangles[:, 1]], points[triangles[:, 2]]
    ab, ac = b - a, c - a
    denominator = 2.0 * (ab[:, 0] * ac[:, 1] - ab[:, 1] * ac[:, 0])
    ab2, ac2 = (ab**2).sum(axis=1), (ac**2).sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ux = (ac[:, 1] * ab2 - ab[:, 1] * ac2) / denominator
        uy = (ab[:, 0] * ac2 - ac[:, 0] * ab2) / denominator
    centres = a + np.column_stack([ux, uy])
    centres[np.abs(denominator) < 1e-12] = np.nan
    return centres


# ---- reachability ----------------------------------------------------------
def reachable_region(grid: OccupancyGrid, start_xy: tuple[float, float], clearance: float) -> np.ndarray:
    """Cells with `clearance` to obstacles that the robot's centre can reach from the start (8-connected).

    A start inside the margin (the robot stands close to a wall) joins the
    region of the nearest cell that has the clearance.
    """
    roomy = grid.obstacle_distance >= clearance
    labels, count = ndimage.label(roomy, structure=np.ones((3, 3), dtype=bool))
    if count == 0:
        raise ValueError(f"no cell of the map has {clearance:.2f} m of clearance")
    row, col = (int(v) for v in grid.world_to_cell(*start_xy))
    if not grid.in_bounds(row, col):
        raise ValueError(f"start ({start_xy[0]:.2f}, {start_xy[1]:.2f}) lies outside the map")
    if labels[row, col] == 0:
        _, (near_rows, near_cols) = ndimage.distance_transform_edt(~roomy, return_indices=True)
        row, col = int(near_rows[row, col]), int(near_cols[row, col])
    return labels == labels[row, col]


def _in_mask(grid: OccupancyGrid, mask: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Which world points fall in a True cell of `mask` (False outside the map or for NaN)."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    result = np.zeros(len(points), dtype=bool)
    finite = np.isfinite(points).all(axis=1)
    rows, cols = grid.world_to_cell(points[finite, 0], points[finite, 1])
    inside = grid.in_bounds(rows, cols)
    hits = np.zeros(len(rows), dtype=bool)
    hits[inside] = mask[rows[inside], cols[inside]]
    result[finite] = hits
    return result


def _goal_spot(grid: OccupancyGrid, point: np.ndarray, region: np.ndarray, config: ExplorationConfig):
    """The point pushed off walls to the goal clearance, or None when no reachable spot is that near."""
    # has_room allows half a cell; asking half a cell more guarantees clearance() >= goal_clearance
    pushed = push_off_walls(
        grid, float(point[0]), float(point[1]), config.goal_clearance + 0.5 * grid.resolution, config.max_push
    )
    if pushed is None or not _in_mask(grid, region, np.array(pushed))[0]:
        return None
    return np.array(pushed)


def _merge_close(
    grid: OccupancyGrid, points: np.ndarray, region: np.ndarray, config: ExplorationConfig
) -> np.ndarray:
    """Cluster, push off walls, and repeat until every goal is min_goal_distance from the others.

    Clustering merges into cluster means; pushing can bring two goals close
    again, so the closest pair is merged (and pushed) until none is too close.
    """
    if len(points) == 0:
        return points.reshape(0, 2)
    if len(points) > 1:
        labels = fcluster(linkage(points, method="centroid"), config.min_goal_distance, criterion="distance")
        points = np.array([points[labels == k].mean(axis=0) for k in np.unique(labels)])
    weights = np.ones(len(points))
    spots = [_goal_spot(grid, p, region, config) for p in points]
    keep = [i for i, s in enumerate(spots) if s is not None]
    goals, weights = np.array([spots[i] for i in keep]).reshape(-1, 2), weights[keep]
    while len(goals) > 1:
        gaps = np.hypot(*(goals[:, None, :] - goals[None, :, :]).transpose(2, 0, 1))
        np.fill_diagonal(gaps, np.inf)
        i, j = np.unravel_index(int(np.argmin(gaps)), gaps.shape)
        if gaps[i, j] >= config.min_goal_distance:
            break
        merged = (weights[i] * goals[i] + weights[j] * goals[j]) / (weights[i] + weights[j])
        spot = _goal_spot(grid, merged, region, config)
        keep_mask = np.ones(len(goals), dtype=bool)
        keep_mask[[i, j]] = False
        survivor = goals[i] if spot is None else spot
        goals = np.vstack([goals[keep_mask], survivor])
        weights = np.append(weights[keep_mask], weights[i] + weights[j])
    return goals


# ---- coverage goals ----------------------------------------------------------
def _lattice_spots(grid: OccupancyGrid, spacing: float) -> np.ndarray:
    """World centres of every cell on a lattice `spacing` metres apart (candidate goals)."""
    step = max(1, int(round(spacing / grid.resolution)))
    lattice = np.zeros(grid.data.shape, dtype=bool)
    lattice[step // 2 :: step, step // 2 :: step] = True
    return np.column_stack(grid.cell_to_world(*np.nonzero(lattice)))


def _wanted_within(grid: OccupancyGrid, wanted: np.ndarray, spots: np.ndarray, reach_m: float) -> np.ndarray:
    """Per spot, the wanted cells within `reach_m`: a bound on what a view from it can add."""
    reach = int(math.ceil(reach_m / grid.resolution))
    offsets = np.arange(-reach, reach + 1)
    disc = (np.hypot(*np.meshgrid(offsets, offsets)) <= reach).astype(float)
    rows, cols = grid.world_to_cell(spots[:, 0], spots[:, 1])
    return signal.fftconvolve(wanted.astype(float), disc, mode="same")[rows, cols]


def _greedy_views(
    candidates: np.ndarray,
    bound: np.ndarray,
    view_of: Callable[[np.ndarray], np.ndarray],
    wanted: np.ndarray,
    placed: np.ndarray,
    min_distance: float,
    min_gain: int,
    max_count: int,
    enough: Callable[[np.ndarray], bool] = lambda wanted: False,
) -> np.ndarray:
    """Candidates taken one by one, each the one whose view (a cell mask) holds the most cells
    still `wanted`, at least `min_distance` from every goal `placed` so far, until none adds
    `min_gain`, `max_count` are taken or `enough(wanted)`; `wanted` loses what each view holds.

    Lazy greedy: a candidate's gain only shrinks as views are taken, so a heap of old gains (at
    first `bound`, an upper bound) means few views are computed."""
    heap = [(-float(b), int(i)) for i, b in enumerate(bound) if b >= min_gain - 0.5]
    heapq.heapify(heap)
    placed = [np.asarray(p) for p in placed]
    added: list[np.ndarray] = []
    views: dict[int, np.ndarray] = {}
    while heap and len(added) < max_count and not enough(wanted):
        _, index = heapq.heappop(heap)
        spot = candidates[index]
        if placed and min(math.hypot(*(spot - p)) for p in placed) < min_distance:
            continue  # too close now, and forever after
        if index not in views:
            views[index] = view_of(spot)
        gain = int((views[index] & wanted).sum())
        if gain < min_gain:
            continue  # gains only shrink: this spot will never add enough
        if heap and gain < -heap[0][0]:
            heapq.heappush(heap, (-float(gain), index))
            continue
        added.append(spot)
        placed.append(spot)
        wanted &= ~views[index]
    return np.array(added).reshape(-1, 2)


def _coverage_goals(
    grid: OccupancyGrid,
    goals: np.ndarray,
    region: np.ndarray,
    floor: np.ndarray,
    config: ExplorationConfig,
) -> np.ndarray:
    """Goals added greedily where the floor is out of sight, until the coverage target is met.

    Candidates lie on a lattice of reachable spots with the goal clearance,
    at least min_goal_distance from every goal; each round takes the one that
    sees the most floor not yet seen (`_greedy_views`; the bound is the unseen
    floor within view range).
    """
    seen = np.zeros(grid.data.shape, dtype=bool)
    for x, y in goals:
        seen |= visible_cells(grid, x, y, config.view_range)
    unseen = floor & ~seen
    floor_total = float(floor.sum())

    def covered(unseen: np.ndarray) -> bool:
        return 1.0 - unseen.sum() / floor_total >= config.coverage_target

    if covered(unseen):
        return np.zeros((0, 2))
    spots = _lattice_spots(grid, config.candidate_spacing)
    rows, cols = grid.world_to_cell(spots[:, 0], spots[:, 1])
    spots = spots[region[rows, cols] & (grid.obstacle_distance[rows, cols] >= config.goal_clearance)]
    return _greedy_views(
        spots,
        _wanted_within(grid, unseen, spots, config.view_range),
        lambda spot: visible_cells(grid, *spot, config.view_range) & floor,
        unseen,
        goals,
        config.min_goal_distance,
        1,
        config.max_extra_goals,
        covered,
    )


def detectable_from(grid: OccupancyGrid, x: float, y: float, fronts: np.ndarray, config: ExplorationConfig):
    """The wall `fronts` a full turn at (x, y) would detect things on (movement.coverage)."""
    return detectable_wall_fronts(
        grid,
        x,
        y,
        fronts,
        config.detect_min_range,
        config.detect_max_range,
        math.radians(config.detect_max_incidence_deg),
    )


def _facing_spots(grid: OccupancyGrid, undetected: np.ndarray, config: ExplorationConfig) -> np.ndarray:
    """Spots straight out from each stretch of undetected wall front, at a few distances within
    the detection range: where a view of it is best (a pocket the lattice has no spot in)."""
    labels, count = ndimage.label(undetected, structure=np.ones((3, 3), dtype=bool))
    nx, ny = free_side_normals(grid)
    spots = []
    for index in range(1, count + 1):
        rows, cols = np.nonzero(labels == index)
        if len(rows) < config.wall_goal_min_cells:
            continue
        xs, ys = grid.cell_to_world(rows, cols)
        normal = np.array([nx[rows, cols].sum(), ny[rows, cols].sum()])
        if np.hypot(*normal) < 1e-6:
            continue
        normal /= np.hypot(*normal)
        for distance in config.facing_distances:
            spots.append((xs.mean() + distance * normal[0], ys.mean() + distance * normal[1]))
    return np.array(spots).reshape(-1, 2)


def _wall_detection_goals(
    grid: OccupancyGrid,
    goals: np.ndarray,
    region: np.ndarray,
    floor: np.ndarray,
    config: ExplorationConfig,
) -> np.ndarray:
    """Goals added greedily where wall is seen from no goal closely and squarely enough to
    detect a face or ring on it (a stub's side in a pocket, a wall only ever seen askew).

    Floor coverage is not detection: a goal 0.4 m from a face sees it inside the Kinect's
    0.45 m blind range, one 2 m along the wall sees it at 70 degrees. Candidates are the
    lattice spots and the spots facing each undetected stretch (`_facing_spots`), with
    wall_goal_clearance of room and wall_goal_min_distance from every goal. Each round takes
    the one whose full turn detects the most wall not yet detectable; it stops when none adds
    wall_goal_min_cells or after max_wall_goals (`_greedy_views`; the bound is the undetected
    wall within detect_max_range).
    """
    fronts = wall_fronts(grid, floor)
    detected = np.zeros(grid.data.shape, dtype=bool)
    for x, y in goals:
        detected |= detectable_from(grid, x, y, fronts, config)
    undetected = fronts & ~detected
    candidates = np.vstack(
        [_lattice_spots(grid, config.candidate_spacing), _facing_spots(grid, undetected, config)]
    )
    row, col = grid.world_to_cell(candidates[:, 0], candidates[:, 1])
    inside = grid.in_bounds(row, col)
    roomy = np.zeros(len(candidates), dtype=bool)
    roomy[inside] = region[row[inside], col[inside]] & (
        grid.clearance(candidates[inside, 0], candidates[inside, 1]) >= config.wall_goal_clearance
    )
    candidates = candidates[roomy]
    return _greedy_views(
        candidates,
        _wanted_within(grid, undetected, candidates, config.detect_max_range),
        lambda spot: detectable_from(grid, *spot, fronts, config),
        undetected,
        goals,
        config.wall_goal_min_distance,
        config.wall_goal_min_cells,
        config.max_wall_goals,
    )


@dataclass(frozen=True)
class FrontOwners:
    """The wall fronts of the reachable floor (cells and centres) and the goal each belongs to (-1: none)."""

    rows: np.ndarray
    cols: np.ndarray
    xs: np.ndarray
    ys: np.ndarray
    owner: np.ndarray


def front_owners(grid: OccupancyGrid, points, start_xy: tuple[float, float], config: ExplorationConfig):
    """Each wall front some goal detects goes to the goal that sees it nearest its normal."""
    fronts = wall_fronts(grid, reachable_free_cells(grid, start_xy))
    rows, cols = np.nonzero(fronts)
    index = -np.ones(grid.data.shape, dtype=int)
    index[rows, cols] = np.arange(len(rows))
    best = np.full(len(rows), -np.inf)
    owner = -np.ones(len(rows), dtype=int)
    xs, ys = grid.cell_to_world(rows, cols)
    nx, ny = free_side_normals(grid)
    for k, (x, y) in enumerate(points):
        seen = index[detectable_from(grid, x, y, fronts, config)]
        distance = np.hypot(x - xs[seen], y - ys[seen])
        facing = (
            (x - xs[seen]) * nx[rows[seen], cols[seen]] + (y - ys[seen]) * ny[rows[seen], cols[seen]]
        ) / distance
        better = facing > best[seen]
        best[seen[better]], owner[seen[better]] = facing[better], k
    return FrontOwners(rows, cols, xs, ys, owner)


def _points(goals) -> list[tuple[float, float]]:
    return [(g.x, g.y) if hasattr(g, "x") else (float(g[0]), float(g[1])) for g in goals]


def look_arcs(
    grid: OccupancyGrid,
    goals,
    start_xy: tuple[float, float],
    config: ExplorationConfig,
    fronts: FrontOwners | None = None,
) -> list:
    """Per goal, the turn its camera needs to detect what only it detects best (its fronts,
    `front_owners`, computed unless given): the smallest arc holding the bearings of its
    fronts, less the camera's field of view. Returns (first bearing, turn in radians) per
    goal, (None, 0.0) for a goal with no front of its own: what turning only where it pays
    would cost against a full turn at every goal."""
    points = _points(goals)
    fronts = fronts or front_owners(grid, points, start_xy, config)
    arcs = []
    for k, (x, y) in enumerate(points):
        mine = fronts.owner == k
        if not mine.any():
            arcs.append((None, 0.0))
            continue
        bearings = np.sort(np.arctan2(fronts.ys[mine] - y, fronts.xs[mine] - x))
        gaps = np.diff(np.concatenate([bearings, [bearings[0] + 2.0 * math.pi]]))
        widest = int(np.argmax(gaps))
        first = bearings[(widest + 1) % len(bearings)]
        arcs.append((float(first), max(0.0, 2.0 * math.pi - float(gaps[widest]) - config.camera_fov)))
    return arcs


def floor_owners(
    grid: OccupancyGrid, goals, start_xy: tuple[float, float], config: ExplorationConfig
) -> np.ndarray:
    """Per cell, the goal whose well envelope holds it nearest (-1: none, or not reachable floor):
    the floor a well may stand on, seen from well_detect_min_range to well_detect_max_range."""
    points = _points(goals)
    floor = reachable_free_cells(grid, start_xy)
    rows, cols = np.indices(grid.data.shape)
    xs, ys = grid.cell_to_world(rows, cols)
    nearest = np.full(grid.data.shape, np.inf)
    owner = -np.ones(grid.data.shape, dtype=int)
    for k, (x, y) in enumerate(points):
        distance = np.hypot(xs - x, ys - y)
        seen = visible_cells(grid, x, y, config.well_detect_max_range) & floor
        seen &= (distance >= config.well_detect_min_range) & (distance < nearest)
        nearest[seen], owner[seen] = distance[seen], k
    return owner


def owned_weights(front_owner: np.ndarray, floor_owner: np.ndarray | None, count: int, floor_weight: float):
    """Per goal, its share of the owned wall fronts plus `floor_weight` times its share of the
    owned floor (owner arrays hold a goal index or -1; a front or cell already looked at may be
    given as -1, so the weights are of what is left)."""
    weights = np.zeros(count)
    owned = np.bincount(front_owner[front_owner >= 0], minlength=count).astype(float)
    if owned.sum() > 0:
        weights += owned / owned.sum()
    if floor_owner is not None and floor_weight > 0.0:
        counts = np.bincount(floor_owner[floor_owner >= 0], minlength=count).astype(float)
        if counts.sum() > 0:
            weights += floor_weight * counts / counts.sum()
    return weights


def detection_weights(
    grid: OccupancyGrid,
    goals,
    start_xy: tuple[float, float],
    config: ExplorationConfig,
    fronts: FrontOwners | None = None,
) -> np.ndarray:
    """Per goal, the share of what a search may find that it is the one to look at: its own wall
    fronts (`front_owners`, computed unless given: faces and rings) over all owned fronts, plus
    search_floor_weight times its own floor over all floor seen (`floor_owners`: wells).
    Goals that own nothing weigh 0."""
    points = _points(goals)
    if not points:
        return np.zeros(0)
    owner = (fronts or front_owners(grid, points, start_xy, config)).owner
    floor = floor_owners(grid, points, start_xy, config) if config.search_floor_weight > 0.0 else None
    return owned_weights(owner, floor, len(points), config.search_floor_weight)


def search_look_s(turns, config: ExplorationConfig) -> np.ndarray:
    """Seconds each goal's visit costs besides driving: its look-around (`turns`, radians) at
    search_look_rps and a stop."""
    return config.search_stop_s + np.asarray(turns, dtype=float) / config.search_look_rps


def wall_detection_coverage(
    grid: OccupancyGrid, goals, start_xy: tuple[float, float], config: ExplorationConfig | None = None
) -> float:
    """Share of the wall fronts of the reachable floor that a full turn at some goal detects."""
    config = config or ExplorationConfig()
    fronts = wall_fronts(grid, reachable_free_cells(grid, start_xy))
    detected = np.zeros(grid.data.shape, dtype=bool)
    for goal in goals:
        x, y = (goal.x, goal.y) if hasattr(goal, "x") else goal[:2]
        detected |= detectable_from(grid, float(x), float(y), fronts, config)
    return float(detected.sum()) / max(float(fronts.sum()), 1.0)


# ---- tour --------------------------------------------------------------------
@dataclass
class Geodesics:
    """Shortest paths through the reachable region between points (8-connected cells)."""

    lengths: np.ndarray  # N x N metres (far beyond any real path where two points are not connected)
    cells: list[tuple[int, int]]
    searches: list[MCP_Geometric]  # one finished search per source point

    def path(self, grid: OccupancyGrid, source: int, target: int) -> np.ndarray:
        """World points (K x 2) of the shortest path from point `source` to point `target`."""
        cells = np.asarray(self.searches[source].traceback(self.cells[target]))
        xs, ys = grid.cell_to_world(cells[:, 0], cells[:, 1])
        return np.column_stack([xs, ys])


def geodesics(grid: OccupancyGrid, region: np.ndarray, points: np.ndarray) -> Geodesics:
    """Path lengths between every pair of points, and the searches to trace the paths."""
    rows, cols = grid.world_to_cell(points[:, 0], points[:, 1])
    cells = [(int(r), int(c)) for r, c in zip(rows, cols)]
    weights = np.where(region, 1.0, np.inf)
    lengths = np.zeros((len(points), len(points)))
    searches = []
    for i, cell in enumerate(cells):
        search = MCP_Geometric(weights)
        costs, _ = search.find_costs([cell])
        lengths[i] = [costs[c] * grid.resolution for c in cells]
        searches.append(search)
    lengths = np.minimum(lengths, lengths.T)
    straight = np.hypot(*(points[:, None, :] - points[None, :, :]).transpose(2, 0, 1))
    return Geodesics(np.where(np.isfinite(lengths), lengths, 1e3 + straight), cells, searches)


def tour_order(lengths: np.ndarray, passes: int = 20) -> list[int]:
    """Open tour over nodes 1..N-1 starting at node 0: nearest neighbour, then 2-opt."""
    count = len(lengths)
    order, left = [0], set(range(1, count))
    while left:
        nearest = min(left, key=lambda j: lengths[order[-1], j])
        order.append(nearest)
        left.remove(nearest)
    for _ in range(passes):
        improved = False
        for i in range(1, count - 1):
            for j in range(i + 1, count):
                a, b, c = order[i - 1], order[i], order[j]
                before = lengths[a, b] + (lengths[c, order[j + 1]] if j + 1 < count else 0.0)
                after = lengths[a, c] + (lengths[b, order[j + 1]] if j + 1 < count else 0.0)
                if after < before - 1e-9:
                    order[i : j + 1] = order[i : j + 1][::-1]
                    improved = True
        if not improved:
            break
    return order[1:]


def tour_from(
    grid: OccupancyGrid,
    start_xy: tuple[float, float],
    points: np.ndarray,
    config: ExplorationConfig,
    weights: np.ndarray | None = None,
    look_s: np.ndarray | None = None,
) -> list[int]:
    """Indices of `points` in tour order by path from `start_xy`: the order that finds soonest
    (`search_order`, with each point's detection weight and look time) when tour_for is
    "finding" and both are given, else the shortest (nearest neighbour and 2-opt).

    A wander starts wherever the brain's last search left the robot: going on
    with the planned tour from its first goal left can cross the arena to come
    back (gen_1001: 80 s to reach the wells beside the start). The goals left
    are toured again from here.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(points) < 2:
        return list(range(len(points)))
    region = reachable_region(grid, start_xy, config.passage_clearance)
    nodes = np.vstack([np.asarray(start_xy, dtype=float), points])
    lengths = geodesics(grid, region, nodes).lengths
    with_start = (None if values is None else np.concatenate([[0.0], values]) for values in (weights, look_s))
    return [node - 1 for node in visiting_order(lengths, *with_start, config)]


def visiting_order(
    lengths: np.ndarray, weights: np.ndarray | None, look_s: np.ndarray | None, config: ExplorationConfig
) -> list[int]:
    """Nodes 1..N-1 of `lengths` from node 0: the order that finds soonest (`search_order`, each
    node's detection weight and look time, node 0's unused) when tour_for is "finding" and both
    are given, else the shortest tour (nearest neighbour and 2-opt)."""
    order = tour_order(lengths, config.two_opt_passes)
    if config.tour_for != "finding" or weights is None or look_s is None:
        return order
    return search_order(lengths, weights, look_s, config.search_drive_mps, order, config.two_opt_passes)


def tour_length(lengths: np.ndarray, order: list[int]) -> float:
    """Metres of the open tour from node 0 through `order`."""
    nodes = [0, *order]
    return float(sum(lengths[a, b] for a, b in zip(nodes[:-1], nodes[1:])))


# ---- headings ----------------------------------------------------------------
def _path_heading(path: np.ndarray, at_end: bool, lookahead: float) -> float | None:
    """Direction of travel over the first (or last) `lookahead` metres of a path; None for a point."""
    if len(path) < 2:
        return None
    steps = np.hypot(*np.diff(path, axis=0).T)
    arc = np.concatenate([[0.0], np.cumsum(steps)])
    if at_end:
        tail = path[min(int(np.searchsorted(arc, arc[-1] - lookahead)), len(path) - 2)]
        vector = path[-1] - tail
    else:
        vector = path[min(int(np.searchsorted(arc, lookahead)), len(path) - 1)] - path[0]
    return float(math.atan2(vector[1], vector[0]))


def _mark_driving_view(
    grid: OccupancyGrid, walls: np.ndarray, seen: np.ndarray, path: np.ndarray, config: ExplorationConfig
) -> None:
    """Mark the wall cells the camera sees while the robot drives along `path`, looking ahead."""
    steps = np.hypot(*np.diff(path, axis=0).T)
    arc = np.concatenate([[0.0], np.cumsum(steps)])
    for s in np.arange(0.0, arc[-1], config.drive_view_spacing):
        i = int(np.searchsorted(arc, s))
        heading = _path_heading(path[i:], False, config.lookahead)
        if heading is None:
            continue
        fan = cast_fan(
            grid, *path[i], fan_angles(grid, config.view_range, heading, config.camera_fov), config.view_range
        )
        in_window = fan.hit & (fan.hit_range >= config.camera_min_range)
        rows, cols = fan.hit_row[in_window], fan.hit_col[in_window]
        on_wall = walls[rows, cols]
        seen[rows[on_wall], cols[on_wall]] = True


def _sweep(first: int, last: int, count: int) -> np.ndarray:
    """Heading indices passed when turning the short way from index `first` to `last` (both included)."""
    delta = (last - first) % count
    if delta > count // 2:
        delta -= count
    step = 1 if delta >= 0 else -1
    return (first + np.arange(0, delta + step, step)) % count


def look_headings(
    grid: OccupancyGrid,
    points: np.ndarray,
    geodesic: Geodesics,
    order: list[int],
    config: ExplorationConfig,
) -> list[float]:
    """A heading per goal (in visiting order) that brings the most not-yet-seen wall surface into view.

    The robot is followed along the tour: what its camera sees while it
    drives each leg (looking ahead) counts as seen. At a goal it turns from
    its arrival direction to the goal heading and later on to the next leg's
    direction (the short way each time), seeing everything the field of view
    sweeps over. Of the headings that see nearly the most new wall cells
    (within min_new_wall_cells of the best), those that end with at least
    min_new_wall_cells of wall in view are preferred (the robot stops facing
    a wall, not open floor), and of those the one that turns least wins.
    """
    walls = surface_mask(grid)
    seen = np.zeros(grid.data.shape, dtype=bool)
    candidates = np.linspace(-math.pi, math.pi, config.heading_count, endpoint=False)
    step = 2.0 * math.pi / config.heading_count
    nodes = [0, *order]
    headings: list[float] = []
    for k in range(1, len(nodes)):
        source, here = nodes[k - 1], nodes[k]
        leg = geodesic.path(grid, source, here)
        _mark_driving_view(grid, walls, seen, leg, config)
        x, y = points[here]
        arrival = _path_heading(leg, True, config.lookahead)
        after = geodesic.path(grid, here, nodes[k + 1]) if k + 1 < len(nodes) else np.zeros((0, 2))
        departure = _path_heading(after, False, config.lookahead)
        fan = cast_fan(grid, x, y, fan_angles(grid, config.view_range), config.view_range)
        in_window = fan.hit & (fan.hit_range >= config.camera_min_range)
        rows, cols = fan.hit_row[in_window], fan.hit_col[in_window]
        on_wall = walls[rows, cols]
        rows, cols, bearings = rows[on_wall], cols[on_wall], fan.angles[in_window][on_wall]
        offsets = np.angle(np.exp(1j * (bearings[None, :] - candidates[:, None])))
        in_view = np.abs(offsets) <= config.camera_fov / 2.0
        new = ~seen[rows, cols]
        arrive_index = (
            None if arrival is None else int(round((arrival + math.pi) / step)) % config.heading_count
        )
        leave_index = (
            None if departure is None else int(round((departure + math.pi) / step)) % config.heading_count
        )
        sweeps, turns, gains = [], np.zeros(config.heading_count), np.zeros(config.heading_count, dtype=int)
        for index in range(config.heading_count):
            arriving = _sweep(arrive_index, index, config.heading_count) if arrive_index is not None else []
            leaving = _sweep(index, leave_index, config.heading_count) if leave_index is not None else []
            passed = np.unique(np.concatenate([[index], arriving, leaving])).astype(int)
            sweeps.append(in_view[passed].any(axis=0))
            gains[index] = int((sweeps[-1] & new).sum())
            turns[index] = max(len(arriving) - 1, 0) + max(len(leaving) - 1, 0)
        good = np.nonzero(gains >= gains.max() - config.min_new_wall_cells)[0]
        facing_walls = good[in_view[good].sum(axis=1) >= config.min_new_wall_cells]
        if len(facing_walls):
            good = facing_walls
        best = int(good[np.argmin(turns[good])])
        seen[rows[sweeps[best]], cols[sweeps[best]]] = True
        headings.append(float(candidates[best]))
    return headings


# ---- public API ----------------------------------------------------------------
def plan_exploration(
    grid: OccupancyGrid, start_xy: tuple[float, float], config: ExplorationConfig | None = None
) -> ExplorationPlan:
    """Exploration goals in visiting order, with the intermediate steps that produced them."""
    config = config or ExplorationConfig()
    region = reachable_region(grid, start_xy, config.passage_clearance)
    corners = harris_corners(grid, config)
    triangles = np.zeros((0, 3), dtype=int)
    centres = np.zeros((0, 2))
    if len(corners) >= 3:
        try:
            triangles = Delaunay(corners).simplices
        except QhullError:
            triangles = np.zeros((0, 3), dtype=int)
        centres = circumcentres(corners, triangles)
        closed_free = ~closed_obstacles(grid, config.robot_radius)
        centres = centres[_in_mask(grid, closed_free & grid.free_mask, centres)]
        centres = centres[_in_mask(grid, ndimage.binary_dilation(region, iterations=4), centres)]
    shaped = _merge_close(grid, centres, region, config)
    floor = reachable_free_cells(grid, start_xy)
    added = _coverage_goals(grid, shaped, region, floor, config)
    wall_added = _wall_detection_goals(grid, np.vstack([shaped, added]).reshape(-1, 2), region, floor, config)
    points = np.vstack([shaped, added, wall_added]).reshape(-1, 2)
    if len(points) == 0:
        return ExplorationPlan(
            [], corners, triangles, centres, shaped, added, 0.0, np.zeros((1, 1)), wall_added
        )
    nodes = np.vstack([np.asarray(start_xy, dtype=float), points])
    geodesic = geodesics(grid, region, nodes)
    fronts = front_owners(grid, points, start_xy, config)
    arcs = [(None, 0.0), *look_arcs(grid, points, start_xy, config, fronts)]  # per node; the start has none
    order = visiting_order(
        geodesic.lengths,
        np.concatenate([[0.0], detection_weights(grid, points, start_xy, config, fronts)]),
        np.concatenate([[0.0], search_look_s([turn for _, turn in arcs[1:]], config)]),
        config,
    )
    headings = look_headings(grid, nodes, geodesic, order, config)
    goals = []
    for (x, y), heading, (first, turn) in zip(nodes[order], headings, [arcs[node] for node in order]):
        yaw = heading if first is None else math.remainder(first + config.camera_fov / 2.0, 2.0 * math.pi)
        goals.append(ExplorationGoal(float(x), float(y), yaw, turn))
    visiting = [0, *order]
    return ExplorationPlan(
        goals,
        corners,
        triangles,
        centres,
        shaped,
        added,
        tour_length(geodesic.lengths, order),
        geodesic.lengths[np.ix_(visiting, visiting)],
        wall_added,
    )


def exploration_goals(
    grid: OccupancyGrid, start_xy: tuple[float, float], config: ExplorationConfig | None = None
) -> list[ExplorationGoal]:
    """Smart exploration goals from the static map, in tour order from `start_xy`."""
    return plan_exploration(grid, start_xy, config).goals


def grid_baseline_goals(
    grid: OccupancyGrid,
    start_xy: tuple[float, float],
    spacing: float = 1.0,
    clearance: float = ExplorationConfig().goal_clearance,
    passage_clearance: float = ExplorationConfig().passage_clearance,
) -> list[ExplorationGoal]:
    """The naive baseline: reachable spots on a `spacing` lattice, each next one the nearest (straight line).

    The lattice starts half a spacing inside the free area's bounding box;
    a lattice point without `clearance` is dropped. Each goal looks along the
    way it was approached, so the robot does not stop to turn.
    """
    region = reachable_region(grid, start_xy, passage_clearance)
    rows, cols = np.nonzero(grid.free_mask)
    xs, ys = grid.cell_to_world(rows, cols)
    lattice_x = np.arange(xs.min() + spacing / 2.0, xs.max(), spacing)
    lattice_y = np.arange(ys.min() + spacing / 2.0, ys.max(), spacing)
    points = np.array([(x, y) for y in lattice_y for x in lattice_x]).reshape(-1, 2)
    keep = _in_mask(grid, region & (grid.obstacle_distance >= clearance), points)
    left = [tuple(p) for p in points[keep]]
    here = (float(start_xy[0]), float(start_xy[1]))
    goals: list[ExplorationGoal] = []
    while left:
        nearest = min(left, key=lambda p: math.hypot(p[0] - here[0], p[1] - here[1]))
        left.remove(nearest)
        yaw = math.atan2(nearest[1] - here[1], nearest[0] - here[0])
        goals.append(ExplorationGoal(float(nearest[0]), float(nearest[1]), yaw))
        here = nearest
    return goals
