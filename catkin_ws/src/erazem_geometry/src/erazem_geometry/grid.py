"""Occupancy grid geometry: world <-> cell, free space, clearance.

The one grid type of the project (ROS `nav_msgs/OccupancyGrid` semantics:
int8 values, -1 unknown, 0 free .. 100 occupied, row 0 at the map origin,
i.e. the bottom of the PGM). Navigation, detectors, robustifiers and movement
all ask it the same questions: is this point free, how far to the nearest
obstacle, is there room for the robot.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy import ndimage

UNKNOWN = -1
FREE = 0
OCCUPIED = 100
OCCUPIED_THRESHOLD = 65  # cells at or above this value are obstacles (map_server's 0.65)
FREE_THRESHOLD = 20  # cells in [0, this) are free (map_server's 0.196)


@dataclass
class OccupancyGrid:
    """A 2-D occupancy grid with its placement in the world."""

    data: np.ndarray  # int8, shape (rows = height, cols = width)
    resolution: float  # metres per cell
    origin_x: float = 0.0  # world position of cell (0, 0)'s outer corner
    origin_y: float = 0.0
    origin_yaw: float = 0.0
    frame_id: str = "map"
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.data = np.asarray(self.data, dtype=np.int8)
        if self.data.ndim != 2:
            raise ValueError(f"occupancy data must be 2-D, got shape {self.data.shape}")
        if not (self.resolution > 0 and math.isfinite(self.resolution)):
            raise ValueError(f"map resolution must be positive, got {self.resolution}")
        origin = (self.origin_x, self.origin_y, self.origin_yaw)
        if not all(math.isfinite(v) for v in origin):
            raise ValueError(f"map origin (x, y, yaw) must be finite, got {origin}")

    @classmethod
    def from_msg(cls, msg) -> OccupancyGrid:
        """From a nav_msgs/OccupancyGrid (duck-typed, no ROS import)."""
        info = msg.info
        width, height = int(info.width), int(info.height)
        data = np.asarray(msg.data, dtype=np.int8)
        if data.size != width * height:
            raise ValueError(f"map data has {data.size} cells, info says {width}x{height}")
        q = info.origin.orientation
        yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
        return cls(
            data.reshape(height, width),
            float(info.resolution),
            float(info.origin.position.x),
            float(info.origin.position.y),
            yaw,
            msg.header.frame_id or "map",
        )

    @property
    def height(self) -> int:
        return self.data.shape[0]

    @property
    def width(self) -> int:
        return self.data.shape[1]

    # ---- coordinates ---------------------------------------------------
    def world_to_cell(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """(row, col) integer indices of world points (may lie outside the grid)."""
        gy, gx = self._grid_units(x, y)
        return np.floor(gy).astype(int), np.floor(gx).astype(int)

    def world_to_cell_fraction(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """(row, col) of world points in cell units with cell centres at whole numbers: the coordinates
        scipy.ndimage.map_coordinates interpolates a per-cell table at."""
        gy, gx = self._grid_units(x, y)
        return gy - 0.5, gx - 0.5

    def _grid_units(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """World points in cells from the grid's origin corner, along its rows and columns."""
        dx = np.asarray(x, dtype=float) - self.origin_x
        dy = np.asarray(y, dtype=float) - self.origin_y
        c, s = math.cos(self.origin_yaw), math.sin(self.origin_yaw)
        return (-s * dx + c * dy) / self.resolution, (c * dx + s * dy) / self.resolution

    def cell_to_world(self, row, col) -> tuple[np.ndarray, np.ndarray]:
        """World (x, y) of cell centres."""
        gx = (np.asarray(col, dtype=float) + 0.5) * self.resolution
        gy = (np.asarray(row, dtype=float) + 0.5) * self.resolution
        c, s = math.cos(self.origin_yaw), math.sin(self.origin_yaw)
        return self.origin_x + c * gx - s * gy, self.origin_y + s * gx + c * gy

    def in_bounds(self, row, col) -> np.ndarray:
        row, col = np.asarray(row), np.asarray(col)
        return (row >= 0) & (row < self.height) & (col >= 0) & (col < self.width)

    # ---- cell classes --------------------------------------------------
    @cached_property
    def occupied_mask(self) -> np.ndarray:
        return self.data >= OCCUPIED_THRESHOLD

    @cached_property
    def free_mask(self) -> np.ndarray:
        return (self.data >= 0) & (self.data < FREE_THRESHOLD)

    @cached_property
    def unknown_mask(self) -> np.ndarray:
        return ~(self.occupied_mask | self.free_mask)

    @cached_property
    def obstacle_distance(self) -> np.ndarray:
        """Metres from each cell centre to the nearest non-free cell (walls and unknown)."""
        not_free = ~self.free_mask
        if not not_free.any():
            return np.full(self.data.shape, np.inf)
        return ndimage.distance_transform_edt(~not_free) * self.resolution

    @cached_property
    def wall_distance(self) -> np.ndarray:
        """Metres from each cell centre to the nearest occupied cell (unknown ignored)."""
        if not self.occupied_mask.any():
            return np.full(self.data.shape, np.inf)
        return ndimage.distance_transform_edt(~self.occupied_mask) * self.resolution

    # ---- queries ---------------------------------------------------------
    def _lookup(self, table: np.ndarray, x, y, outside) -> np.ndarray:
        row, col = self.world_to_cell(x, y)
        inside = self.in_bounds(row, col)
        out = np.full(np.shape(row), outside, dtype=table.dtype)
        out[inside] = table[row[inside], col[inside]]
        return out

    def is_free(self, x, y):
        """True where the world point lies in a free cell (False outside the map)."""
        result = self._lookup(self.free_mask, x, y, False)
        return bool(result) if result.ndim == 0 else result

    def clearance(self, x, y):
        """Metres from a world point to the nearest wall or unknown cell (0 outside the map)."""
        result = self._lookup(self.obstacle_distance, x, y, 0.0)
        return float(result) if result.ndim == 0 else result

    def has_room(self, x, y, radius: float):
        """True where a disc of `radius` around the point is free of obstacles.

        Cell-centre distances understate the true gap by up to half a cell, so
        half a cell is allowed for.
        """
        result = self._lookup(self.obstacle_distance, x, y, 0.0) + 0.5 * self.resolution >= radius
        return bool(result) if np.ndim(result) == 0 else result

    def segment_is_free(self, x0: float, y0: float, x1: float, y1: float, radius: float = 0.0) -> bool:
        """True when every point on the segment has `radius` of room (sampled at half a cell)."""
        length = math.hypot(x1 - x0, y1 - y0)
        steps = max(2, int(math.ceil(length / (0.5 * self.resolution))) + 1)
        t = np.linspace(0.0, 1.0, steps)
        xs, ys = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
        if radius <= 0.0:
            return bool(np.all(self.is_free(xs, ys)))
        return bool(np.all(self.has_room(xs, ys, radius)))


def roomy_region(
    grid: OccupancyGrid,
    start_xy: tuple[float, float],
    wall_room_m: float,
    discs: Iterable[tuple[float, float]] = (),
    disc_room_m: float = 0.0,
    escape_radius_m: float = 0.5,
) -> np.ndarray:
    """Cells a disc robot starting at `start_xy` can drive to: 8-connected cells with `wall_room_m`
    from the map's obstacles and `disc_room_m` from the centre of each of `discs` (wells, not on the
    map). A start without that room (parked beside a wall) takes the regions of the roomy cells within
    `escape_radius_m`, as a planner plans from the nearest free cell. All False when there are none."""
    rows, cols = np.indices(grid.data.shape)
    x, y = grid.cell_to_world(rows, cols)
    roomy = grid.obstacle_distance + 0.5 * grid.resolution >= wall_room_m
    for dx, dy in discs:
        roomy &= np.hypot(x - dx, y - dy) >= disc_room_m
    labels, _ = ndimage.label(roomy, structure=np.ones((3, 3), dtype=bool))
    row, col = grid.world_to_cell(*start_xy)
    if grid.in_bounds(row, col) and roomy[row, col]:
        return labels == labels[row, col]  # not the escape's union: it would reach across a thin wall
    near = np.hypot(x - start_xy[0], y - start_xy[1]) <= escape_radius_m
    start_labels = np.unique(labels[near & roomy])
    return np.isin(labels, start_labels[start_labels > 0])


def displaced(grid: OccupancyGrid, shift_x: float, shift_y: float, turn_rad: float) -> OccupancyGrid:
    """`grid`'s content moved against its frame: turned by `turn_rad` about the grid's centre,
    then shifted by (`shift_x`, `shift_y`) m; same cells, origin and frame.

    A map as imperfect as a surveyed one (the fault `map_shifted`): what stood at p in the
    world stands at the moved p in the map. Each cell takes the nearest source cell's value;
    cells whose source lies outside the grid are unknown."""
    rows, cols = np.indices(grid.data.shape)
    x, y = grid.cell_to_world(rows, cols)
    centre_x, centre_y = grid.cell_to_world((grid.height - 1) / 2.0, (grid.width - 1) / 2.0)
    dx, dy = x - shift_x - centre_x, y - shift_y - centre_y
    c, s = math.cos(turn_rad), math.sin(turn_rad)
    source_x, source_y = centre_x + c * dx + s * dy, centre_y - s * dx + c * dy
    data = grid._lookup(grid.data, source_x, source_y, np.int8(UNKNOWN))
    return OccupancyGrid(data, grid.resolution, grid.origin_x, grid.origin_y, grid.origin_yaw, grid.frame_id)
