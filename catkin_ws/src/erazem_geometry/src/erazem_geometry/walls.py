"""Walls of the static map: nearest wall, its line, its normal, approach points.

Faces hang on walls and rings float beside them, so a detection's measured
position (noisy along the viewing ray) is tied to the map: a breadth-first
search finds the nearest occupied cell, a Hough transform on the occupied
cells around it finds the wall line, and the wall normal on the side where the
robot stands gives the object's facing direction and a point in front of it to
drive to. Cylinders and goals use `push_off_walls` to get room for the robot.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import cv2
import numpy as np
from scipy import ndimage

from erazem_geometry.grid import OccupancyGrid

# BFS neighbourhood: 8-connected, so the search front is a square ring.
_NEIGHBOURS = ((-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1))


class NoWallNearError(ValueError):
    """No wall (or no straight wall line) lies close enough to the object."""


@dataclass(frozen=True)
class WallLine:
    """A straight piece of wall in world coordinates (metres), endpoints p0 -> p1."""

    x0: float
    y0: float
    x1: float
    y1: float

    @property
    def direction(self) -> np.ndarray:
        """Unit vector along the wall, p0 -> p1."""
        d = np.array([self.x1 - self.x0, self.y1 - self.y0])
        return d / np.linalg.norm(d)

    @property
    def length(self) -> float:
        return math.hypot(self.x1 - self.x0, self.y1 - self.y0)

    def foot(self, x: float, y: float) -> np.ndarray:
        """Closest point to (x, y) on the infinite line through the segment."""
        p0, d = np.array([self.x0, self.y0]), self.direction
        return p0 + d * float(np.dot(np.array([x, y]) - p0, d))

    def line_distance(self, x: float, y: float) -> float:
        """Distance from (x, y) to the infinite line."""
        return float(np.linalg.norm(np.array([x, y]) - self.foot(x, y)))

    def segment_distance(self, x: float, y: float) -> float:
        """Distance from (x, y) to the segment itself."""
        p0, d = np.array([self.x0, self.y0]), self.direction
        t = float(np.clip(np.dot(np.array([x, y]) - p0, d), 0.0, self.length))
        return float(np.linalg.norm(np.array([x, y]) - (p0 + t * d)))


@dataclass(frozen=True)
class WallAnchor:
    """Where a wall object sits: its wall, the outward normal and the wall surface point."""

    wall_cell: tuple[int, int]  # (row, col) of the nearest occupied cell
    line: WallLine
    normal: tuple[float, float]  # unit normal pointing to the free side the viewer is on
    surface_x: float  # the object's position projected onto the wall surface
    surface_y: float

    @property
    def facing_yaw(self) -> float:
        """Heading of the normal: the direction the object on the wall looks."""
        return math.atan2(self.normal[1], self.normal[0])


def nearest_wall_cell(grid: OccupancyGrid, x: float, y: float, max_radius: float = 0.6) -> tuple[int, int]:
    """(row, col) of the occupied cell nearest to (x, y), found by BFS within `max_radius` metres.

    The search may start outside the map (a detection beyond its edge) and
    spreads over every cell, free or not, so it reaches walls seen through
    unknown space too. Among cells of the same BFS ring the one closest to the
    point in metres wins.
    """
    row0, col0 = (int(v) for v in grid.world_to_cell(x, y))
    radius_cells = int(math.ceil(max_radius / grid.resolution))
    occupied = grid.occupied_mask
    seen = {(row0, col0)}
    frontier = deque([(row0, col0, 0)])
    best: tuple[float, int, int] | None = None
    best_ring = None
    while frontier:
        row, col, ring = frontier.popleft()
        if best_ring is not None and ring > best_ring:
            break
        if 0 <= row < grid.height and 0 <= col < grid.width and occupied[row, col]:
            cx, cy = grid.cell_to_world(row, col)
            dist = math.hypot(float(cx) - x, float(cy) - y)
            if best is None or dist < best[0]:
                best, best_ring = (dist, row, col), ring
            continue
        if ring >= radius_cells:
            continue
        for dr, dc in _NEIGHBOURS:
            nxt = (row + dr, col + dc)
            if nxt not in seen:
                seen.add(nxt)
                frontier.append((nxt[0], nxt[1], ring + 1))
    if best is None:
        raise NoWallNearError(f"no occupied map cell within {max_radius:.2f} m of ({x:.2f}, {y:.2f})")
    return best[1], best[2]


def surface_mask(grid: OccupancyGrid) -> np.ndarray:
    """Occupied cells that touch a free cell: the wall surfaces the robot can see.

    Hough runs on this edge image rather than on the filled occupied area, so
    a thick wall or a cube gives its outline, not lines across its inside.
    """
    key = "walls.surface_mask"
    if key not in grid._cache:
        touches_free = ndimage.binary_dilation(
            grid.free_mask, structure=ndimage.generate_binary_structure(2, 1)
        )
        grid._cache[key] = grid.occupied_mask & touches_free
    return grid._cache[key]


def _patch(grid: OccupancyGrid, cell: tuple[int, int], radius_cells: int) -> tuple[np.ndarray, int, int]:
    """Wall-surface cells around `cell` as a uint8 image (255 = surface) and its top-left (row, col)."""
    row, col = cell
    r0, c0 = max(0, row - radius_cells), max(0, col - radius_cells)
    r1, c1 = min(grid.height, row + radius_cells + 1), min(grid.width, col + radius_cells + 1)
    return surface_mask(grid)[r0:r1, c0:c1].astype(np.uint8) * 255, r0, c0


def _refine(grid: OccupancyGrid, patch: np.ndarray, r0: int, c0: int, seg: np.ndarray) -> WallLine:
    """A Hough segment with its direction refined by a total least-squares fit of nearby surface cells.

    Hough's angle step and the staircase of a rasterised diagonal wall leave a
    few degrees of error; fitting the cells in a band around the segment,
    twice with a narrowing band, removes it. The endpoints stay those Hough
    found (projected onto the fitted line), so a wall ending at a junction
    does not grow into the wall it meets.
    """
    xa, ya, xb, yb = (float(v) for v in seg)
    start, end = np.array([xa, ya]), np.array([xb, yb])
    length = float(np.linalg.norm(end - start))
    base, d = start, (end - start) / length
    rows, cols = np.nonzero(patch)
    pts = np.stack([cols, rows], axis=1).astype(float)  # (x = col, y = row) in patch pixels
    for band in (2.0, 1.2):
        rel = pts - start
        along = rel @ ((end - start) / length)
        across = np.abs((pts - base) @ np.array([-d[1], d[0]]))
        near = (across <= band) & (along >= -2.0) & (along <= length + 2.0)
        if near.sum() < 3:
            break
        vx, vy, px, py = cv2.fitLine(pts[near].astype(np.float32), cv2.DIST_L2, 0, 0.01, 0.01).ravel()
        fit_d = np.array([vx, vy], dtype=float)
        if abs(float(np.dot(fit_d, d))) < math.cos(math.radians(10.0)):
            break
        d = fit_d * np.sign(np.dot(fit_d, d))
        base = np.array([px, py], dtype=float)
    a = base + float(np.dot(start - base, d)) * d
    b = base + float(np.dot(end - base, d)) * d
    wx0, wy0 = grid.cell_to_world(r0 + a[1], c0 + a[0])
    wx1, wy1 = grid.cell_to_world(r0 + b[1], c0 + b[0])
    return WallLine(float(wx0), float(wy0), float(wx1), float(wy1))


def wall_line_near(
    grid: OccupancyGrid,
    wall_cell: tuple[int, int],
    patch_radius: float = 0.75,
    min_length: float = 0.25,
    near_xy: tuple[float, float] | None = None,
    viewer_xy: tuple[float, float] | None = None,
    max_view_angle: float = math.radians(80.0),
) -> WallLine:
    """The straight wall nearest to `near_xy` (default: `wall_cell`), by Hough transform on a local patch.

    `cv2.HoughLinesP` runs on the wall-surface cells within `patch_radius`
    metres of the wall cell; each segment's direction is refined by a line
    fit. With a `viewer_xy`, walls the viewer would see at more than
    `max_view_angle` from their normal are dropped (a face on such a wall
    could not have been detected). The segment closest to the object wins;
    where several are about as close (a corner), the one seen most squarely.
    Raises NoWallNearError when no wall qualifies.
    """
    radius_cells = max(3, int(math.ceil(patch_radius / grid.resolution)))
    patch, r0, c0 = _patch(grid, wall_cell, radius_cells)
    min_cells = max(3, int(round(min_length / grid.resolution)))
    segments = cv2.HoughLinesP(
        patch, rho=1, theta=math.pi / 180.0, threshold=min_cells, minLineLength=min_cells, maxLineGap=2
    )
    if segments is None:
        raise NoWallNearError(
            f"no straight wall of {min_length:.2f} m within {patch_radius:.2f} m of map cell {wall_cell}"
        )
    if near_xy is None:
        near_xy = tuple(float(v) for v in grid.cell_to_world(*wall_cell))
    lines = [_refine(grid, patch, r0, c0, seg) for seg in segments[:, 0, :]]
    angles = [0.0] * len(lines)
    if viewer_xy is not None:
        angles = [_view_angle(line, near_xy, viewer_xy) for line in lines]
        keep = [i for i, angle in enumerate(angles) if angle <= max_view_angle]
        if not keep:
            raise NoWallNearError(
                f"no wall near map cell {wall_cell} faces the viewer at ({viewer_xy[0]:.2f}, "
                f"{viewer_xy[1]:.2f}) within {math.degrees(max_view_angle):.0f} deg"
            )
        lines, angles = [lines[i] for i in keep], [angles[i] for i in keep]
    distances = [line.segment_distance(*near_xy) for line in lines]
    closest = min(distances)
    tied = [i for i, dist in enumerate(distances) if dist <= closest + grid.resolution]
    return lines[min(tied, key=lambda i: (angles[i], distances[i]))]


def _view_angle(line: WallLine, at_xy: tuple[float, float], viewer_xy: tuple[float, float]) -> float:
    """Angle between the wall's normal (viewer side) and the sight line from its point near `at_xy`."""
    foot = line.foot(*at_xy)
    sight = np.asarray(viewer_xy, dtype=float) - foot
    norm = float(np.linalg.norm(sight))
    if norm < 1e-9:
        return 0.0
    normal = np.array(wall_normal_towards(line, viewer_xy))
    return math.acos(float(np.clip(np.dot(normal, sight) / norm, -1.0, 1.0)))


def wall_normal_towards(line: WallLine, viewer_xy: tuple[float, float]) -> tuple[float, float]:
    """Unit normal of the wall line on the side where `viewer_xy` (the robot) stands."""
    d = line.direction
    normal = np.array([-d[1], d[0]])
    foot = line.foot(*viewer_xy)
    if float(np.dot(np.asarray(viewer_xy, dtype=float) - foot, normal)) < 0.0:
        normal = -normal
    return float(normal[0]), float(normal[1])


def free_side_normal(grid: OccupancyGrid, line: WallLine, at_xy: tuple[float, float]) -> tuple[float, float]:
    """Unit normal of the wall line towards the side with more free cells near `at_xy`.

    For callers without a viewer position (e.g. an averaged detection): the
    side of the wall the robot can stand on.
    """
    d = line.direction
    normal = np.array([-d[1], d[0]])
    foot = line.foot(*at_xy)
    offsets = np.arange(2, 9) * grid.resolution
    score = []
    for sign in (1.0, -1.0):
        xs = foot[0] + sign * normal[0] * offsets
        ys = foot[1] + sign * normal[1] * offsets
        score.append(int(np.count_nonzero(grid.is_free(xs, ys))))
    if score[1] > score[0]:
        normal = -normal
    return float(normal[0]), float(normal[1])


def _surface_offset(grid: OccupancyGrid, line: WallLine, foot: np.ndarray, normal: np.ndarray) -> float:
    """Distance from the line to the wall's surface on the normal's side near `foot` (metres).

    The Hough line runs along some row of a wall a few cells thick; the
    surface is where the occupied cells end when stepping out along the
    normal, averaged over a short stretch of wall so that the staircase of a
    diagonal wall does not bias it.
    """
    step = 0.25 * grid.resolution
    offsets = np.arange(-3.0 * grid.resolution, 6.0 * grid.resolution, step)
    found = []
    for shift in np.linspace(-3.0, 3.0, 13) * grid.resolution:
        start = foot + line.direction * shift
        xs, ys = start[0] + normal[0] * offsets, start[1] + normal[1] * offsets
        rows, cols = grid.world_to_cell(xs, ys)
        inside = grid.in_bounds(rows, cols)
        occupied = np.zeros(len(offsets), dtype=bool)
        occupied[inside] = grid.occupied_mask[rows[inside], cols[inside]]
        if occupied.any():
            found.append(offsets[np.nonzero(occupied)[0].max()] + step / 2.0)
    return float(np.median(found)) if found else 0.0


def sight_line_hit(
    grid: OccupancyGrid, viewer_xy: tuple[float, float], target_xy: tuple[float, float], min_cells: int = 5
) -> tuple[float, float] | None:
    """First wall point on the straight line from the viewer to the target, or None.

    Sampled every quarter cell; only occupied blobs of at least `min_cells`
    cells count as walls; a viewer standing in a wall sees nothing.
    """
    v, t = np.asarray(viewer_xy, dtype=float), np.asarray(target_xy, dtype=float)
    length = float(np.linalg.norm(t - v))
    steps = max(2, int(math.ceil(length / (0.25 * grid.resolution))) + 1)
    s = np.linspace(0.0, 1.0, steps)
    xs, ys = v[0] + s * (t[0] - v[0]), v[1] + s * (t[1] - v[1])
    rows, cols = grid.world_to_cell(xs, ys)
    inside = grid.in_bounds(rows, cols)
    occupied = np.zeros(steps, dtype=bool)
    occupied[inside] = _solid_mask(grid, min_cells)[rows[inside], cols[inside]]
    if occupied[0] or not occupied.any():
        return None
    first = int(np.argmax(occupied))
    return float(xs[first]), float(ys[first])


def _solid_mask(grid: OccupancyGrid, min_cells: int) -> np.ndarray:
    """Occupied cells in 8-connected blobs of at least `min_cells` cells (no map speckle)."""
    key = f"walls.solid_mask.{min_cells}"
    if key not in grid._cache:
        labels, count = ndimage.label(grid.occupied_mask, structure=np.ones((3, 3), dtype=bool))
        sizes = np.bincount(labels.ravel(), minlength=count + 1)
        big = sizes >= min_cells
        big[0] = False
        grid._cache[key] = big[labels]
    return grid._cache[key]


def anchor_on_wall(
    grid: OccupancyGrid,
    object_xy: tuple[float, float],
    viewer_xy: tuple[float, float] | None,
    search_radius: float = 0.6,
    patch_radius: float = 0.75,
) -> WallAnchor:
    """Nearest wall cell, wall line, outward normal and surface point of an object on a wall.

    With a `viewer_xy` (where the camera stood) the object must be visible:
    when the sight line to the measured position runs into a wall first (a
    depth error put it behind the wall), the point where it meets the wall is
    used instead (if within `search_radius`), since the bearing of a
    detection is far more precise than its depth. The normal then points to the viewer's side; without a viewer,
    to the side with more free space. Raises NoWallNearError when no wall is near.
    """
    x, y = float(object_xy[0]), float(object_xy[1])
    if viewer_xy is not None:
        hit = sight_line_hit(grid, viewer_xy, (x, y))
        if hit is not None and math.hypot(hit[0] - x, hit[1] - y) <= search_radius:
            x, y = hit
    cell = nearest_wall_cell(grid, x, y, search_radius)
    line = wall_line_near(grid, cell, patch_radius, near_xy=(x, y), viewer_xy=viewer_xy)
    if viewer_xy is not None:
        normal = np.array(wall_normal_towards(line, viewer_xy))
    else:
        normal = np.array(free_side_normal(grid, line, (x, y)))
    foot = line.foot(x, y)
    surface = foot + normal * _surface_offset(grid, line, foot, normal)
    return WallAnchor(cell, line, (float(normal[0]), float(normal[1])), float(surface[0]), float(surface[1]))


def approach_point_for_wall_object(
    grid: OccupancyGrid,
    object_xy: tuple[float, float],
    viewer_xy: tuple[float, float] | None,
    distance: float,
    search_radius: float = 0.6,
    patch_radius: float = 0.75,
) -> tuple[float, float, float]:
    """(x, y, yaw): `distance` metres out from the wall surface in front of the object, facing it.

    The point lies on the wall normal through the object's projection onto
    the wall surface, on the viewer's side; yaw points back at the wall.
    Raises NoWallNearError when no wall is within `search_radius`.
    """
    anchor = anchor_on_wall(grid, object_xy, viewer_xy, search_radius, patch_radius)
    nx, ny = anchor.normal
    return (
        anchor.surface_x + distance * nx,
        anchor.surface_y + distance * ny,
        math.atan2(-ny, -nx),
    )


def _nearest_indices(mask: np.ndarray) -> np.ndarray:
    """For every cell, (row, col) of the nearest cell where `mask` is False (EDT indices)."""
    return ndimage.distance_transform_edt(mask, return_distances=False, return_indices=True)


def _push_tables(grid: OccupancyGrid) -> dict:
    """Cached per grid: clearance gradient and nearest-obstacle / nearest-free cell indices."""
    key = "walls.push_tables"
    if key not in grid._cache:
        not_free = ~grid.free_mask
        grad_row, grad_col = np.gradient(grid.obstacle_distance) if not_free.any() else (None, None)
        grid._cache[key] = {
            "to_obstacle": _nearest_indices(grid.free_mask) if not_free.any() else None,
            "to_free": _nearest_indices(not_free) if grid.free_mask.any() else None,
            "grad_row": grad_row,
            "grad_col": grad_col,
        }
    return grid._cache[key]


def _away_direction(grid: OccupancyGrid, tables: dict, row: int, col: int, x: float, y: float) -> np.ndarray:
    """Unit world direction of increasing clearance at a free cell.

    The distance field's gradient where it is well defined; on a ridge (two
    walls equally near) straight away from the nearest obstacle cell.
    """
    g_row, g_col = tables["grad_row"][row, col], tables["grad_col"][row, col]  # metres per cell
    c, s = math.cos(grid.origin_yaw), math.sin(grid.origin_yaw)
    away = np.array([c * g_col - s * g_row, s * g_col + c * g_row]) / grid.resolution
    if np.linalg.norm(away) < 0.5:
        nx, ny = grid.cell_to_world(*tables["to_obstacle"][:, row, col])
        away = np.array([x - float(nx), y - float(ny)])
    norm = float(np.linalg.norm(away))
    return away / norm if norm > 1e-9 else away


def push_off_walls(
    grid: OccupancyGrid, x: float, y: float, clearance: float, max_shift: float = 0.5
) -> tuple[float, float] | None:
    """Move (x, y) away from walls until a disc of `clearance` metres around it is free.

    Follows the clearance gradient (distance to walls and unknown space), so
    it never crosses a wall. A point inside an obstacle first jumps to the
    nearest free cell. Returns None when the room is not reached within
    `max_shift` metres (a corridor narrower than 2 * clearance, say).
    """
    if grid.has_room(x, y, clearance):
        return float(x), float(y)
    tables = _push_tables(grid)
    if tables["to_free"] is None:
        return None
    px, py = float(x), float(y)
    step = 0.5 * grid.resolution
    for _ in range(int(math.ceil(max_shift / step)) + 4):
        if math.hypot(px - x, py - y) > max_shift:
            return None
        if grid.has_room(px, py, clearance):
            return px, py
        row, col = (int(v) for v in grid.world_to_cell(px, py))
        if not grid.in_bounds(row, col):
            return None
        if not grid.free_mask[row, col]:
            fx, fy = grid.cell_to_world(*tables["to_free"][:, row, col])
            px, py = float(fx), float(fy)
            continue
        away = _away_direction(grid, tables, row, col, px, py)
        if not away.any():
            return None
        need = clearance - float(grid.clearance(px, py))
        move = max(step, min(need, 2.0 * grid.resolution))
        px, py = px + move * away[0], py + move * away[1]
    return None
