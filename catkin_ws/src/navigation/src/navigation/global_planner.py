"""Global planning on the costmap: Dijkstra (skimage.graph.MCP_Geometric), 8-connected.

The cost of a cell is 1 + cost_weight * cost / 252 (navfn-like: free space
costs path length, inflated space more), inscribed and lethal cells are
impassable. The goal is moved to the nearest cell the robot can reach from
where it is (same connected component of traversable cells) when it lies in
inflated space near a wall, up to goal_snap_radius away; a goal inside a wall,
off the map, or with no reachable cell that near is rejected with a reason.
A start inside inscribed space (the robot ended close to a wall) plans from the
nearest traversable cell.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from skimage.graph import MCP_Geometric

from navigation.costmap import MAX_NON_LETHAL, Costmap


@dataclass(frozen=True)
class PlannerConfig:
    """Global planner parameters (config/planner.yaml documents each)."""

    cost_weight: float = 3.0
    goal_snap_radius: float = 0.5
    goal_snap_margin: float = 0.05
    start_escape_radius: float = 0.5

    def __post_init__(self) -> None:
        if self.cost_weight < 0.0 or self.goal_snap_radius < 0.0 or self.start_escape_radius < 0.0:
            raise ValueError("planner weights and radii must be non-negative")


class PlanningError(ValueError):
    """No plan: the message says why (it becomes the action's result text)."""

    def __init__(self, reason: str, static: bool):
        super().__init__(reason)
        self.reason = reason
        self.static = static  # True when the static map alone rules the goal out


@dataclass
class Plan:
    path: np.ndarray  # K x 2 world points, start to goal
    goal_xy: tuple[float, float]  # the goal actually planned to
    snapped_by: float  # metres the goal was moved (0 when not)
    cost: float


class GlobalPlanner:
    """Plans on a Costmap; `plan` raises PlanningError with a reason."""

    def __init__(self, config: PlannerConfig):
        self.config = config
        self._cached_key: tuple[Costmap, int] | None = None
        self._cached_weights = np.zeros((0, 0))

    def plan(self, costmap: Costmap, start_xy: tuple[float, float], goal_xy: tuple[float, float]) -> Plan:
        grid = costmap.grid
        res = grid.resolution
        traversable = costmap.traversable()
        start = self._cell(costmap, start_xy, "start")
        goal = self._cell(costmap, goal_xy, "goal")
        if costmap.grid.unknown_mask[goal]:
            raise PlanningError(
                f"goal ({goal_xy[0]:.2f}, {goal_xy[1]:.2f}) lies in unknown space, outside the mapped free area",
                True,
            )
        if costmap.static_lethal[goal]:
            raise PlanningError(
                f"goal ({goal_xy[0]:.2f}, {goal_xy[1]:.2f}) lies inside an obstacle of the static map", True
            )
        start = self._nearest(traversable, start, self.config.start_escape_radius / res)
        if start is None:
            raise PlanningError(
                f"robot at ({start_xy[0]:.2f}, {start_xy[1]:.2f}) has no free cell within"
                f" {self.config.start_escape_radius:.2f} m",
                False,
            )
        labels = costmap.components()
        region = labels == labels[start]
        snapped = None
        if not region[goal]:
            # a moved goal keeps goal_snap_margin beyond the inscribed radius: on the very edge of
            # inscribed space a few cm of localisation jitter block the last approach for good
            roomy = region & (
                costmap.obstacle_distance >= costmap.config.inscribed_radius + self.config.goal_snap_margin
            )
            snapped = self._nearest(roomy, goal, self.config.goal_snap_radius / res)
        if snapped is None:
            snapped = self._nearest(region, goal, self.config.goal_snap_radius / res)
        if snapped is None:
            raise PlanningError(
                f"goal ({goal_xy[0]:.2f}, {goal_xy[1]:.2f}) is unreachable: no reachable pose within"
                f" {self.config.goal_snap_radius:.2f} m of it",
                not self._static_reachable(costmap, start, goal),
            )
        mcp = MCP_Geometric(self._weights(costmap))
        cumulative, _ = mcp.find_costs([start], [snapped], find_all_ends=False)
        if not math.isfinite(cumulative[snapped]):
            raise PlanningError("no path found between start and goal", False)
        cells = np.asarray(mcp.traceback(snapped))
        xs, ys = grid.cell_to_world(cells[:, 0], cells[:, 1])
        path = np.column_stack([xs, ys])
        snapped_by = math.hypot(snapped[0] - goal[0], snapped[1] - goal[1]) * res
        if snapped_by == 0.0:
            path[-1] = goal_xy
        goal_used = (float(path[-1, 0]), float(path[-1, 1]))
        return Plan(path, goal_used, snapped_by, float(cumulative[snapped]) * res)

    def _weights(self, costmap: Costmap) -> np.ndarray:
        """Per-cell step costs (inf where impassable), cached for the costmap's current version."""
        key = (costmap, costmap.version)
        if (
            self._cached_key is None
            or self._cached_key[0] is not costmap
            or self._cached_key[1] != costmap.version
        ):
            traversable = costmap.traversable()
            self._cached_weights = np.where(
                traversable,
                1.0 + self.config.cost_weight * costmap.costs.astype(float) / MAX_NON_LETHAL,
                np.inf,
            )
            self._cached_key = key
        return self._cached_weights

    def _cell(self, costmap: Costmap, xy: tuple[float, float], what: str) -> tuple[int, int]:
        if not all(math.isfinite(v) for v in xy):
            raise PlanningError(f"{what} position {xy} is not finite", True)
        row, col = costmap.grid.world_to_cell(xy[0], xy[1])
        if not costmap.grid.in_bounds(row, col):
            raise PlanningError(f"{what} ({xy[0]:.2f}, {xy[1]:.2f}) lies outside the map", True)
        return int(row), int(col)

    @staticmethod
    def _nearest(mask: np.ndarray, cell: tuple[int, int], max_cells: float) -> tuple[int, int] | None:
        """The mask cell nearest to `cell` within max_cells (searched in a local window)."""
        if mask[cell]:
            return cell
        reach = int(math.ceil(max_cells))
        r0, c0 = max(cell[0] - reach, 0), max(cell[1] - reach, 0)
        window = mask[r0 : cell[0] + reach + 1, c0 : cell[1] + reach + 1]
        rows, cols = np.nonzero(window)
        if len(rows) == 0:
            return None
        d2 = (rows + r0 - cell[0]) ** 2 + (cols + c0 - cell[1]) ** 2
        best = int(np.argmin(d2))
        if d2[best] > max_cells**2:
            return None
        return int(rows[best] + r0), int(cols[best] + c0)

    def _static_reachable(self, costmap: Costmap, start: tuple[int, int], goal: tuple[int, int]) -> bool:
        """Whether the goal would be reachable with the live layer empty."""
        inscribed = costmap.config.inscribed_radius
        static_free = costmap.grid.obstacle_distance >= inscribed
        labels, _ = ndimage.label(static_free, structure=np.ones((3, 3), dtype=bool))
        if labels[start] == 0:
            return False
        return (
            self._nearest(labels == labels[start], goal, self.config.goal_snap_radius / costmap.resolution)
            is not None
        )
