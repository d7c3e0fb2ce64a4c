"""A layered costmap (costmap_2d-like): static map, live obstacles, inflation.

Costs follow costmap_2d: 254 lethal (an obstacle cell), 253 inscribed (the
robot's centre there would touch an obstacle: closer than robot_radius +
footprint_padding, the padding covering the localiser's error), then an exponential decay
252 * exp(-cost_scaling_factor * (d - inscribed)) out to inflation_radius,
0 beyond. The live layer holds scan endpoints within obstacle_range that are
not already walls of the map. A live cell stays marked until a valid return
proves it free: only a beam that returned a hit clears, only up to a cell short
of that hit (raytracing up to raytrace_range), and only cells whose centre it
passes within clear_beam_width of (a beam grazing a cell corner beside a well
says nothing about the well). A beam without a return (NaN: closer than the
Kinect's 0.45 m or nothing at all; +inf: beyond its range) clears nothing, so a
well stays on the map while it is in the blind zone beside the robot. A blind
beam (NaN in the depth band: something closer than the Kinect's 0.45 m) that
neither a map wall nor a live obstacle seen before explains (none within a
cell of its reach) marks its cells from blind_mark_from to its end: a well the
robot never saw from afar, because it turned to face it from close by, is
still not driven into, while a well it saw on the way in (the usual case) adds
no marks in front of it, so the robot can still come close to it.
What lies right behind a hit is unseen, not free: each marked hit also marks
the cells obstacle_depth beyond it along its beam (an obstacle is assumed at
least that thick, a well's diameter), so a goal beside the far side of a well
the camera only saw from the front is moved off it instead of onto the well.
Later beams that pass through those cells to a hit beyond clear them as usual.
Unknown cells of the static map are lethal (the robot never plans into them).
Distances are measured to the near edge of an obstacle cell, not its centre
(a wall's face lies within half a cell of the edge, erazem_world.maps), and the
controller's clearance at a pose is interpolated between cell centres: with
centre distances looked up in the robot's cell, the true gap could be 6 cm
less than the planner believed, and on thin walls (5-6 cm, one cell) the
robot clipped wall ends and was pinned there.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, replace

import numpy as np
from scipy import ndimage

from erazem_geometry.grid import OccupancyGrid

LETHAL = 254
INSCRIBED = 253
MAX_NON_LETHAL = 252


def scan_beams(
    ranges: np.ndarray, angles: np.ndarray, range_min: float, range_max: float, no_return_reach: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Beam ends in the sensor frame (B x 2), which beams hit, which saw something too close.

    A valid range is a hit at that range. NaN (or a range below range_min) is
    a blind beam: in a walled apartment the depth band always sees a surface
    within range_max, so NaN means something closer than range_min; its end is
    drawn at range_min. Anything else (+inf, beyond range_max) is a beam
    without a return, drawn at no_return_reach. Neither ever clears.
    """
    ranges = np.asarray(ranges, dtype=float)
    angles = np.asarray(angles, dtype=float)
    hit = np.isfinite(ranges) & (ranges >= range_min) & (ranges <= range_max)
    blind = np.isnan(ranges) | (np.isfinite(ranges) & (ranges < range_min))
    reach = np.where(hit, ranges, np.where(blind, range_min, no_return_reach))
    return np.column_stack([reach * np.cos(angles), reach * np.sin(angles)]), hit, blind


@dataclass(frozen=True)
class CostmapConfig:
    """Costmap parameters (config/planner.yaml documents each)."""

    robot_radius: float = 0.18
    footprint_padding: float = 0.05
    inflation_radius: float = 0.5
    cost_scaling_factor: float = 5.0
    obstacle_range: float = 2.5
    raytrace_range: float = 3.0
    live_static_margin: float = 0.1
    clear_beam_width: float = 0.025
    blind_mark_from: float = 0.1
    live_padding: float = 0.05
    obstacle_depth: float = 0.25
    live_max_pose_sd: float = 0.25
    live_settle_s: float = 4.0
    live_settle_keep_radius: float = 1.0

    def __post_init__(self) -> None:
        if not 0.0 < self.robot_radius <= self.inflation_radius or self.footprint_padding < 0.0:
            raise ValueError(
                f"need 0 < robot_radius <= inflation_radius and padding >= 0, got {self.robot_radius},"
                f" {self.inflation_radius}, {self.footprint_padding}"
            )
        if self.obstacle_depth < 0.0:
            raise ValueError(f"obstacle_depth must be non-negative, got {self.obstacle_depth}")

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
        self.pose_trusted = True  # whether scans may change the live layer (set_pose_sd)
        self._settle_at: float | None = None  # when to clear what was marked just after relocalising
        self._unpadded: Costmap | None = None  # the view without live_padding, made on first use

    @property
    def resolution(self) -> float:
        return self.grid.resolution

    def clear_live(self, keep_xy: tuple[float, float] | None = None, keep_radius: float = 0.0) -> int:
        """Forget live obstacles (recovery: 'clear costmaps'), except those within keep_radius of keep_xy.

        The robot cannot see what is near it (blind zone, beside and behind the
        camera), so what it saw there must survive a recovery, as
        clear_costmap_recovery's reset_distance keeps the robot's surroundings.
        Returns how many cells were cleared.
        """
        forget = self.live.copy()
        if keep_xy is not None and keep_radius > 0.0:
            rows, cols = np.nonzero(forget)
            xs, ys = self.grid.cell_to_world(rows, cols)
            near = np.hypot(xs - keep_xy[0], ys - keep_xy[1]) <= keep_radius
            forget[rows[near], cols[near]] = False
        cleared = int(forget.sum())
        if cleared:
            self.live[forget] = False
            self._invalidate()
        return cleared

    def set_pose_sd(self, sd: float, now: float, robot_xy: tuple[float, float]) -> int | None:
        """Tell the costmap how sure the localiser is of the robot's position (sd, m) at `now` (s).

        Scans are put into the live layer from the robot's estimated pose; from a wrong one
        they mark phantom obstacles where nothing stands (a kidnapped robot, 2 s before the
        localiser noticed, left marks that kept a person's approach point blocked for the rest
        of the mission). So when the sd rises over live_max_pose_sd the live layer is cleared
        and scans change nothing while it stays over. A re-spread filter collapses within
        0.3 s, sometimes a few dm off; live_settle_s after it is sure again, the live layer is
        cleared once more, except within live_settle_keep_radius of the robot (what it cannot
        see beside and behind it). Returns the cells cleared, else None."""
        cfg = self.config
        trusted = sd <= cfg.live_max_pose_sd
        if self.pose_trusted and not trusted:
            self.pose_trusted, self._settle_at = False, None
            return self.clear_live()
        if trusted and not self.pose_trusted:
            self.pose_trusted, self._settle_at = True, now + cfg.live_settle_s
        if self._settle_at is not None and now >= self._settle_at:
            self._settle_at = None
            return self.clear_live(robot_xy, cfg.live_settle_keep_radius)
        return None

    def _invalidate(self) -> None:
        self._costs = self._distance = self._components = None
        self.version += 1
        if self._unpadded is not None and self._unpadded is not self:
            self._unpadded._invalidate()

    def without_live_padding(self) -> Costmap:
        """This costmap keeping from live obstacles only the room it keeps from walls.

        A read-only view sharing the layers (kept current as scans change them) for a plan that
        finds no way with live_padding: a gap beside a well as wide as the validator's
        (erazem_world.validation) is 0.05 m too narrow with it once the well's arc is marked a
        cell off (gen_1024: the only door to Gargamel stayed shut for 151 s). The footprint
        padding still covers the localiser's error there. Scans must go to this costmap, not
        to the view."""
        if self.config.live_padding == 0.0:
            return self
        if self._unpadded is None:
            view = copy.copy(self)
            view.config = replace(self.config, live_padding=0.0)
            view._costs = view._distance = view._components = None
            view._unpadded = view
            self._unpadded = view
        return self._unpadded

    def update_from_scan(
        self,
        sensor_xy: tuple[float, float],
        endpoints_xy: np.ndarray,
        hit: np.ndarray,
        blind: np.ndarray | None = None,
    ) -> None:
        """Clear along each beam that returned a hit, then mark the hits in range and the blind beams.

        `endpoints_xy` (B x 2, map frame) are beam ends; `hit` says which beams
        returned an obstacle there, `blind` which saw something closer than
        their end (scan_beams). Other beams are ignored: no return is not free
        space (module docstring). Ignored while the pose is not trusted (set_pose_sd).
        """
        if not self.pose_trusted:
            return
        cfg = self.config
        endpoints_xy = np.asarray(endpoints_xy, dtype=float).reshape(-1, 2)
        hit = np.asarray(hit, dtype=bool).reshape(-1)
        sensor = np.asarray(sensor_xy, dtype=float)
        vec = endpoints_xy - sensor
        length = np.hypot(vec[:, 0], vec[:, 1])
        changed = self._clear_along(sensor, vec[hit], length[hit])
        mark = hit & (length <= cfg.obstacle_range)
        if mark.any():
            unit = vec[mark] / np.maximum(length[mark], 1e-9)[:, None]
            row, col = self._hit_and_depth_cells(endpoints_xy[mark], unit)
            if len(row) and not self.live[row, col].all():
                self.live[row, col] = True
                changed = True
        if blind is not None:
            blind = np.asarray(blind, dtype=bool).reshape(-1) & ~hit
            changed |= self._mark_blind(sensor, vec[blind], length[blind])
        if changed:
            self._invalidate()

    def _live_allowed_at(self, row: np.ndarray, col: np.ndarray) -> np.ndarray:
        """Whether each cell may hold a live obstacle (on the map and not a map wall's own margin)."""
        inside = self.grid.in_bounds(row, col)
        allowed = np.zeros(np.shape(row), dtype=bool)
        allowed[inside] = self._live_allowed[row[inside], col[inside]]
        return allowed

    def _hit_and_depth_cells(self, ends: np.ndarray, unit: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Cells (rows, cols) from each hit to obstacle_depth beyond it along its beam.

        A beam's depth stops at the first sample that leaves the map or comes
        near a map wall, so it never reaches through a wall; a hit near a wall
        (the wall itself) marks nothing.
        """
        grid = self.grid
        step = 0.5 * grid.resolution
        t = np.arange(int(np.floor(self.config.obstacle_depth / step)) + 1) * step
        row, col = grid.world_to_cell(
            ends[:, 0:1] + unit[:, 0:1] * t[None, :], ends[:, 1:2] + unit[:, 1:2] * t[None, :]
        )
        keep = np.cumprod(self._live_allowed_at(row, col), axis=1).astype(bool)
        return row[keep], col[keep]

    def _mark_blind(self, sensor: np.ndarray, vec: np.ndarray, length: np.ndarray) -> bool:
        """Mark blind beams from blind_mark_from to their end, unless a wall or a live obstacle explains them."""
        if not len(length):
            return False
        grid = self.grid
        step = 0.5 * grid.resolution
        # look a little past the end: a wall there (localisation error) explains the beam too
        reach = length + self.config.live_static_margin + grid.resolution
        t = np.arange(int(np.ceil(reach.max() / step)) + 1) * step
        unit = vec / np.maximum(length, 1e-9)[:, None]
        px = sensor[0] + unit[:, 0:1] * t[None, :]
        py = sensor[1] + unit[:, 1:2] * t[None, :]
        row, col = grid.world_to_cell(px, py)
        inside = grid.in_bounds(row, col)
        allowed = self._live_allowed_at(row, col)
        known = ndimage.binary_dilation(self.live, structure=np.ones((3, 3), dtype=bool))
        seen = np.zeros(px.shape, dtype=bool)
        seen[inside] = known[row[inside], col[inside]]
        explained = ~((allowed & ~seen) | (t[None, :] > reach[:, None])).all(axis=1)
        mark = (
            ~explained[:, None]
            & (t[None, :] >= self.config.blind_mark_from)
            & (t[None, :] <= length[:, None])
            & allowed
        )
        if not mark.any():
            return False
        row, col = row[mark], col[mark]
        if self.live[row, col].all():
            return False
        self.live[row, col] = True
        return True

    def _clear_along(self, sensor: np.ndarray, vec: np.ndarray, length: np.ndarray) -> bool:
        """Clear live cells that beams (sensor + vec, all returned hits) pass through near their centre."""
        if not len(length) or not self.live.any():
            return False
        grid = self.grid
        cfg = self.config
        # stop a cell short of the hit so the obstacle itself is never cleared
        clear_len = np.minimum(length - grid.resolution, cfg.raytrace_range)
        if clear_len.max() <= 0.0:
            return False
        step = 0.5 * grid.resolution
        t = np.arange(int(np.ceil(clear_len.max() / step)) + 1) * step
        unit = vec / np.maximum(length, 1e-9)[:, None]
        beam = np.broadcast_to(np.arange(len(length))[:, None], (len(length), len(t)))
        keep = t[None, :] < clear_len[:, None]
        px = sensor[0] + unit[:, 0:1] * t[None, :]
        py = sensor[1] + unit[:, 1:2] * t[None, :]
        row, col = grid.world_to_cell(px[keep], py[keep])
        beam = beam[keep]
        inside = grid.in_bounds(row, col)
        row, col, beam = row[inside], col[inside], beam[inside]
        live = self.live[row, col]
        row, col, beam = row[live], col[live], beam[live]
        if not len(row):
            return False
        cx, cy = grid.cell_to_world(row, col)
        dx, dy = cx - sensor[0], cy - sensor[1]
        along = dx * unit[beam, 0] + dy * unit[beam, 1]
        across = np.abs(dx * unit[beam, 1] - dy * unit[beam, 0])
        free = (across <= cfg.clear_beam_width) & (along <= clear_len[beam])
        if not free.any():
            return False
        self.live[row[free], col[free]] = False
        return True

    @property
    def lethal(self) -> np.ndarray:
        return self.static_lethal | self.live

    @property
    def obstacle_distance(self) -> np.ndarray:
        """Metres from each cell centre to the nearest obstacle cell's edge (0 in one); live ones count
        live_padding nearer.

        A live obstacle is known only by the arc the camera saw, placed with the
        localiser's error, so the robot keeps live_padding more room from it
        than from a map wall (a gap beside a well must be wider to be used).
        """
        if self._distance is None:
            res = self.grid.resolution
            distance = np.full(self.live.shape, np.inf)
            if self.static_lethal.any():
                distance = np.maximum(
                    ndimage.distance_transform_edt(~self.static_lethal) * res - 0.5 * res, 0.0
                )
            if self.live.any():
                live = ndimage.distance_transform_edt(~self.live) * res - 0.5 * res - self.config.live_padding
                distance = np.minimum(distance, np.maximum(live, 0.0))
            self._distance = distance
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
        """Distance to the nearest obstacle at world points, bilinear between cell centres (0 in an
        obstacle cell or outside the map)."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        row, col = self.grid.world_to_cell(x, y)
        inside = self.grid.in_bounds(row, col)
        out = np.zeros(np.shape(row))
        lethal = np.zeros(np.shape(row), dtype=bool)
        r, c = row[inside], col[inside]
        lethal[inside] = self.static_lethal[r, c] | self.live[r, c]  # not the whole grid's union per call
        keep = inside & ~lethal
        if keep.any():
            rows, cols = self.grid.world_to_cell_fraction(x[keep], y[keep])
            out[keep] = ndimage.map_coordinates(self.obstacle_distance, [rows, cols], order=1, mode="nearest")
        return out
