"""What the camera has already looked at in this tour, so exploration goals skip it (docs/movement.md).

The tour's goals are planned so that each wall front and each stretch of floor
belongs to one goal (`exploration.front_owners`, `exploration.floor_owners`),
and each goal turns through its own. But the Kinect is open all the time: on
the way to a goal, and while it stands to talk, the robot looks at walls other
goals own. A front counts as looked at once it has been inside the camera's
detection envelope (the detectability bench's: 0.6-2.5 m, within 50 degrees of
its normal, inside the 60 degree field of view) for `seen_dwell_s` in all (long
enough for the robustifier's four detections); floor likewise in the wells'
envelope (0.9-2.5 m). Then:

* a goal with fewer than `seen_min_front_cells` of its own fronts and less than
  `seen_min_floor_share` of its own floor left is not driven to at all;
* a goal's look-around turns only as far as its fronts left need;
* the tour from here weighs each goal by what it has left, not by what it owns.

Only the planned look-arounds use this: a later pass (a search one tour did
not end) turns a full circle at every goal whatever was looked at.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from erazem_geometry.grid import OccupancyGrid
from movement.coverage import detectable_floor, detectable_wall_fronts
from movement.exploration import (
    ExplorationConfig,
    FrontOwners,
    floor_owners,
    front_owners,
    owned_weights,
)

Pose2D = tuple[float, float, float]
_EPS_S = 1e-6  # sim times are sums of float periods: 0.25 s may come as 0.2499999


@dataclass(frozen=True)
class ViewMemoryConfig:
    """When a wall front or floor cell counts as looked at (config/movement.yaml documents each)."""

    seen_dwell_s: float = 1.2
    seen_sample_s: float = 0.25
    seen_max_gap_s: float = 0.5
    seen_min_front_cells: int = 5
    seen_min_floor_share: float = 0.2

    def __post_init__(self) -> None:
        if self.seen_dwell_s < 0.0 or self.seen_sample_s <= 0.0 or self.seen_max_gap_s < self.seen_sample_s:
            raise ValueError("need seen_dwell_s >= 0, seen_sample_s > 0 and seen_max_gap_s >= seen_sample_s")
        if self.seen_min_front_cells < 1 or not 0.0 <= self.seen_min_floor_share <= 1.0:
            raise ValueError("need seen_min_front_cells >= 1 and 0 <= seen_min_floor_share <= 1")


@dataclass
class _Owners:
    goals: tuple[tuple[float, float], ...]
    fronts: FrontOwners
    floor_owner: np.ndarray
    front_mask: np.ndarray  # the owned fronts as a map mask


def _map_key(grid: OccupancyGrid) -> tuple:
    return (
        grid.data.shape,
        grid.resolution,
        grid.origin_x,
        grid.origin_y,
        grid.origin_yaw,
        hash(grid.data.tobytes()),
    )


class ViewMemory:
    """Seconds the camera has held each map cell in its detection envelope, and what that leaves
    each exploration goal to look at."""

    def __init__(self, exploration: ExplorationConfig, config: ViewMemoryConfig | None = None):
        self.exploration = exploration
        self.config = config or ViewMemoryConfig()
        self._grid: OccupancyGrid | None = None
        self._key: tuple | None = None
        self._front_dwell = np.zeros((0, 0))
        self._floor_dwell = np.zeros((0, 0))
        self._last_sample: float | None = None
        self._owners: _Owners | None = None

    def _use_grid(self, grid: OccupancyGrid) -> None:
        """Keep the memory for the same map (even as a new object); a new map starts it afresh."""
        if grid is self._grid:
            return
        key = _map_key(grid)
        self._grid = grid
        if key != self._key:
            self._key = key
            self._front_dwell = np.zeros(grid.data.shape)
            self._floor_dwell = np.zeros(grid.data.shape)
            self._last_sample = None
            self._owners = None

    def set_goals(self, grid: OccupancyGrid, goals: list[tuple[float, ...]]) -> None:
        """The tour's goals on this map: which fronts and floor each owns (start: the first goal)."""
        self._use_grid(grid)
        points = tuple((float(goal[0]), float(goal[1])) for goal in goals)
        if self._owners is not None and self._owners.goals == points:
            return
        if not points:
            self._owners = None
            return
        fronts = front_owners(grid, points, points[0], self.exploration)
        mask = np.zeros(grid.data.shape, dtype=bool)
        mask[fronts.rows, fronts.cols] = True
        self._owners = _Owners(points, fronts, floor_owners(grid, points, points[0], self.exploration), mask)

    def due(self, now: float) -> bool:
        """Whether a view at sim time `now` is sampled (seen_sample_s after the last sample): the
        caller may skip looking up the pose when it is not."""
        last = self._last_sample
        return last is None or not 0.0 <= now - last < self.config.seen_sample_s - _EPS_S

    def note(self, grid: OccupancyGrid | None, pose: Pose2D | None, now: float) -> None:
        """The camera at `pose` (the base's map pose; it looks along the base's heading) at sim
        time `now`: every seen_sample_s, what is in its envelope gains the time since the last sample
        (at most seen_max_gap_s: a pause in sampling is not time spent looking)."""
        if grid is None or pose is None:
            return
        self._use_grid(grid)
        if self._owners is None:
            return
        if not self.due(now):
            return
        last = self._last_sample
        dt = (
            self.config.seen_sample_s
            if last is None or now < last
            else min(now - last, self.config.seen_max_gap_s)
        )
        self._last_sample = now
        e = self.exploration
        x, y, yaw = pose
        fronts = detectable_wall_fronts(
            grid,
            x,
            y,
            self._owners.front_mask,
            e.detect_min_range,
            e.detect_max_range,
            math.radians(e.detect_max_incidence_deg),
            yaw,
            e.camera_fov,
        )
        floor = detectable_floor(
            grid,
            x,
            y,
            self._owners.floor_owner >= 0,
            e.well_detect_min_range,
            e.well_detect_max_range,
            yaw,
            e.camera_fov,
        )
        self._front_dwell[fronts] += dt
        self._floor_dwell[floor] += dt

    def _unseen(self, dwell: np.ndarray) -> np.ndarray:
        """True where `dwell` (seconds in view) is short of seen_dwell_s: not looked at yet."""
        return dwell < self.config.seen_dwell_s - _EPS_S

    def _front_left(self) -> np.ndarray:
        """Per owned front (in `_Owners` order), True while it is not looked at yet."""
        owners = self._owners
        return self._unseen(self._front_dwell[owners.fronts.rows, owners.fronts.cols])

    def fronts_left(self, index: int) -> tuple[np.ndarray, np.ndarray]:
        """World (xs, ys) of goal `index`'s own fronts not looked at yet."""
        owners = self._owners
        if owners is None:
            return np.zeros(0), np.zeros(0)
        mine = (owners.fronts.owner == index) & self._front_left()
        return owners.fronts.xs[mine], owners.fronts.ys[mine]

    def floor_left_share(self, index: int) -> float:
        """Share of goal `index`'s own floor not looked at yet (0 for a goal with none)."""
        owners = self._owners
        if owners is None:
            return 1.0
        mine = owners.floor_owner == index
        total = int(mine.sum())
        if total == 0:
            return 0.0
        return float((mine & self._unseen(self._floor_dwell)).sum()) / total

    def nothing_left(self, index: int) -> bool:
        """True when goal `index` has fewer than seen_min_front_cells own fronts and less than
        seen_min_floor_share of its own floor left to look at (False without goals)."""
        if self._owners is None or not 0 <= index < len(self._owners.goals):
            return False
        xs, _ = self.fronts_left(index)
        return (
            len(xs) < self.config.seen_min_front_cells
            and self.floor_left_share(index) < self.config.seen_min_floor_share
        )

    def weights_left(self, count: int) -> np.ndarray | None:
        """Per goal, `exploration.owned_weights` of what is left (None without goals)."""
        owners = self._owners
        if owners is None or len(owners.goals) != count:
            return None
        fronts = np.where(self._front_left(), owners.fronts.owner, -1)
        floor = np.where(self._unseen(self._floor_dwell), owners.floor_owner, -1)
        return owned_weights(fronts, floor, count, self.exploration.search_floor_weight)


def turn_for_fronts(
    x: float, y: float, yaw: float, xs: np.ndarray, ys: np.ndarray, camera_fov: float, planned: float
) -> float:
    """Radians to turn left from `yaw` at (x, y) until every front at (xs, ys) has been inside the
    camera's field of view, at most the `planned` look-around; 0 when none is left."""
    if len(xs) == 0:
        return 0.0
    right_edge = yaw - camera_fov / 2.0
    offsets = np.mod(np.arctan2(ys - y, xs - x) - right_edge, 2.0 * math.pi)
    return float(min(planned, max(0.0, float(offsets.max()) - camera_fov)))
