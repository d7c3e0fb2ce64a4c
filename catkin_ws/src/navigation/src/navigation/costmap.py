"""A layered costmap (costmap_2d-like): static map, live obstacles, inflation.

Costs follow costmap_2d: 254 lethal (an obstacle cell), 253 inscribed (the
robot's centre there would touch an obstacle: closer than robot_radius +
footprint_padding, the padding covering cell discretisation), then an exponential decay
252 * exp(-cost_scaling_factor * (d - inscribed)) out to inflation_radius,
0 beyond. The live layer holds scan endpoints within obstacle_range that are
not already walls of the map; each scan also clears the cells its beams pass
through (raytracing up to raytrace_range), so obstacles that moved away vanish.
Unknown cells of the static map are lethal (the robot never plans into them).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from erazem_geometry.grid import OccupancyGrid

LETHAL = 254
INSCRIBED = 253
MAX_NON_LETHAL = 252


@dataclass(frozen=True)
class CostmapConfig:
    """Costmap parameters (config/planner.yaml documents each)."""

    robot_radius: float = 0.18
    footprint_padding: float = 0.03
    inflation_radius: float = 0.5
    cost_scaling_factor: float = 5.0
    obstacle_range: float = 2.5
    raytrace_range: float = 3.0
    live_static_margin: float = 0.1

    def __post_init__(self) -> None:
        if not 0.0 < self.robot_radius <= self.inflation_radius or self.footprint_padding < 0.0:
            raise ValueError(
                f"need 0 < robot_radius <= inflation_radius and padding >= 0, got {self.robot_radius},"
                f" {self.inflation_radius}, {self.footprint_padding}"
            )

    @property
    def inscribed_radius(self) -> float:
        """Clearance (cell-centre distance) below which the robot's disc may touch an obstacle."""
        return self.robot_radius + self.footprint_padding


class Costmap:
    """Static + live obstacle layers over the map grid, with inflation."""

    def __init__(self, grid: OccupancyGrid, config: CostmapConfig):
        self.grid = grid
        self.config = config
        self.static_lethal = ~grid.free_mask
        self.live = np.zeros(grid.data.shape, dtype=bool)
        near_static = grid.obstacle_distance < config.live_static_margin
        self._live_allowed = ~near_static
        self._costs: np.ndarray | None = None
        self._distance: np.ndarray | None = None
        self._components: np.ndarray | None = None
        self.version = 0  # bumped whenever a layer changes, so planners can cache per version

    @property
    def resolution(self) -> float:
        return self.grid.resolution

    def clear_live(self) -> None:
        """Forget every live obstacle (recovery: 'clear costmaps')."""
        if self.live.any():
            self.live[:] = False
            self._invalidate()

    def _invalidate(self) -> None:
        self._costs = self._distance = self._components = None
        self.version += 1

    def update_from_scan(
        self, sensor_xy: tuple[float, float], endpoints_xy: np.ndarray, hit: np.ndarray
    ) -> None:
        """Raytrace-clear along each beam, then mark its endpoint if it hit something in range.

        `endpoints_xy` (B x 2, map frame) are beam ends (for no-return beams, a
        point at raytrace_range); `hit` says which beams returned an obstacle.
        """
        cfg = self.config
        grid = self.grid
        sx, sy = sensor_xy
        endpoints_xy = np.asarray(endpoints_xy, dtype=float).reshape(-1, 2)
        hit = np.asarray(hit, dtype=bool)
        vec = endpoints_xy - np.array([sx, sy])
        length = np.hypot(vec[:, 0], vec[:, 1])
        changed = False
        if len(length):
            clear_len = np.minimum(length, cfg.raytrace_range)
            step = 0.5 * grid.resolution
            samples = int(np.ceil(clear_len.max() / step)) + 1
            t = np.arange(samples) * step
            # stop a cell short of the endpoint so the obstacle itself is not cleared
            keep = t[None, :] < (clear_len[:, None] - grid.resolution)
            unit = vec / np.maximum(length, 1e-9)[:, None]
            px = sx + unit[:, 0:1] * t[None, :]
            py = sy + unit[:, 1:2] * t[None, :]
            row, col = grid.world_to_cell(px[keep], py[keep])
            inside = grid.in_bounds(row, col)
            row, col = row[inside], col[inside]
            if self.live[row, col].any():
                self.live[row, col] = False
                changed = True
        mark = hit & (length <= cfg.obstacle_range)
        if mark.any():
            row, col = grid.world_to_cell(endpoints_xy[mark, 0], endpoints_xy[mark, 1])
            inside = grid.in_bounds(row, col)
            row, col = row[inside], col[inside]
            allowed = self._live_allowed[row, col]
            row, col = row[allowed], col[allowed]
            if len(row) and not self.live[row, col].all():
                self.live[row, col] = True
                changed = True
        if changed:
            self._invalidate()

    @property
    def lethal(self) -> np.ndarray:
        return self.static_lethal | self.live

    @property
    def obstacle_distance(self) -> np.ndarray:
        """Metres from each cell centre to the nearest lethal cell (static or live)."""
        if self._distance is None:
            lethal = self.lethal
            if lethal.any():
                self._distance = ndimage.distance_transform_edt(~lethal) * self.grid.resolution
            else:
                self._distance = np.full(lethal.shape, np.inf)
        return self._distance

    @property
    def costs(self) -> np.ndarray:
        """uint8 costs per cell (see module docstring)."""
        if self._costs is None:
            cfg = self.config
            d = self.obstacle_distance
            decay = MAX_NON_LETHAL * np.exp(-cfg.cost_scaling_factor * (d - cfg.inscribed_radius))
            costs = np.where(d <= cfg.inflation_radius, decay, 0.0)
            costs = np.minimum(costs, MAX_NON_LETHAL)
            costs[d < cfg.inscribed_radius] = INSCRIBED
            costs[self.lethal] = LETHAL
            self._costs = costs.astype(np.uint8)
        return self._costs

    def refresh(self) -> None:
        """Inflate now (costs are cached until a layer changes), e.g. before the first goal arrives."""
        _ = self.costs

    def occupancy_values(self) -> np.ndarray:
        """int8 0..100 view of the costs, as costmap_2d publishes them (99 inscribed, 100 lethal)."""
        costs = self.costs.astype(np.int16)
        values = np.where(costs > 0, 1 + (costs - 1) * 97 // (MAX_NON_LETHAL - 1), 0)
        values[costs == INSCRIBED] = 99
        values[costs == LETHAL] = 100
        return values.astype(np.int8)

    def traversable(self) -> np.ndarray:
        """Cells where the robot's centre may be (cost below inscribed)."""
        return self.costs < INSCRIBED

    def components(self) -> np.ndarray:
        """8-connected regions of traversable cells (0 = not traversable), cached per version."""
        if self._components is None:
            self._components, _ = ndimage.label(self.traversable(), structure=np.ones((3, 3), dtype=bool))
        return self._components

    def clearance_at(self, x, y) -> np.ndarray:
        """Distance to the nearest lethal cell at world points (0 outside the map)."""
        row, col = self.grid.world_to_cell(x, y)
        inside = self.grid.in_bounds(row, col)
        out = np.zeros(np.shape(row))
        out[inside] = self.obstacle_distance[row[inside], col[inside]]
        return out
