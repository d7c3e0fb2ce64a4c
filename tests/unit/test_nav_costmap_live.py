"""The live layer keeps what the robot cannot see: no-return beams, grazing beams and
recoveries leave live obstacles; a drive past a well that is not on the static map
(synthetic Kinect scans with its 0.45 m blind zone) never touches it."""

import math
from pathlib import Path

import numpy as np
import pytest

from erazem_geometry.grid import OCCUPIED, OccupancyGrid
from erazem_geometry.transforms import normalize_angle
from navigation.costmap import INSCRIBED, Costmap, CostmapConfig, scan_beams
from navigation.global_planner import GlobalPlanner, PlannerConfig, PlanningError
from navigation.local_controller import ControllerConfig, LocalController
from navigation.navigator import ABORTED, SUCCEEDED, Navigator, NavigatorConfig
from navigation.raycast import cast_ranges
from navigation.recovery import RecoveryConfig, RecoverySequence

RES = 0.05
KINECT_MIN, KINECT_MAX = 0.45, 8.0
FOV = math.radians(60.0)
CAMERA_AHEAD = 0.10  # camera_link in base_link (pybullet_bridge config)
ROBOT_RADIUS = 0.18
WELL_RADIUS = 0.12


def room() -> OccupancyGrid:
    """4 x 3 m, walls 0.1 m thick: x in [-2, 2], y in [-1.5, 1.5]; inner faces at +-1.9, +-1.4."""
    data = np.zeros((60, 80), dtype=np.int8)
    data[:2, :] = data[-2:, :] = OCCUPIED
    data[:, :2] = data[:, -2:] = OCCUPIED
    return OccupancyGrid(data, RES, origin_x=-2.0, origin_y=-1.5)


def with_well(grid: OccupancyGrid, x: float, y: float, radius: float = WELL_RADIUS) -> OccupancyGrid:
    """The world as the camera sees it: the map plus a well (a disc of occupied cells)."""
    rows, cols = np.indices(grid.data.shape)
    cx, cy = grid.cell_to_world(rows, cols)
    data = grid.data.copy()
    data[np.hypot(cx - x, cy - y) <= radius] = OCCUPIED
    return OccupancyGrid(data, grid.resolution, origin_x=grid.origin_x, origin_y=grid.origin_y)


def kinect_scan(truth: OccupancyGrid, costmap: Costmap, pose, beams: int = 80) -> None:
    """One /scan as the bridge makes it (NaN closer than 0.45 m), fed as the planner node feeds it."""
    sx = pose[0] + CAMERA_AHEAD * math.cos(pose[2])
    sy = pose[1] + CAMERA_AHEAD * math.sin(pose[2])
    angles = np.linspace(-FOV / 2, FOV / 2, beams)
    ranges = cast_ranges(truth, (sx, sy, pose[2]), angles, KINECT_MAX)
    ranges[ranges < KINECT_MIN] = np.nan
    local, hit, blind = scan_beams(ranges, angles, KINECT_MIN, KINECT_MAX, costmap.config.raytrace_range)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    ends = np.column_stack([sx + c * local[:, 0] - s * local[:, 1], sy + s * local[:, 0] + c * local[:, 1]])
    costmap.update_from_scan((sx, sy), ends, hit, blind)


def live_at(costmap: Costmap, x: float, y: float) -> bool:
    return bool(costmap.live[costmap.grid.world_to_cell(x, y)])


def test_scan_beams_marks_only_valid_ranges_as_hits():
    ranges = np.array([1.0, np.nan, np.inf, 0.3, 9.0])
    ends, hit, blind = scan_beams(ranges, np.zeros(5), KINECT_MIN, KINECT_MAX, 3.0)
    assert hit.tolist() == [True, False, False, False, False]
    assert blind.tolist() == [False, True, False, True, False]
    assert ends[:, 0].tolist() == [1.0, KINECT_MIN, 3.0, KINECT_MIN, 3.0]


def test_a_beam_without_a_return_does_not_clear_a_live_obstacle():
    costmap = Costmap(room(), CostmapConfig())
    costmap.update_from_scan((-1.5, 0.01), np.array([[-0.5, 0.01]]), np.array([True]))
    assert live_at(costmap, -0.5, 0.01)
    version = costmap.version
    # NaN or +inf beams, drawn at raytrace_range right through the obstacle
    costmap.update_from_scan((-1.5, 0.01), np.array([[1.5, 0.01]] * 3), np.array([False] * 3))
    assert live_at(costmap, -0.5, 0.01) and costmap.version == version
    assert costmap.costs[costmap.grid.world_to_cell(-0.5, 0.01)] > INSCRIBED


def test_a_hit_beyond_the_obstacle_clears_it_but_not_the_hit_itself():
    costmap = Costmap(room(), CostmapConfig())
    costmap.update_from_scan((-1.5, 0.01), np.array([[-0.5, 0.01]]), np.array([True]))
    costmap.update_from_scan((-1.5, 0.01), np.array([[0.5, 0.01]]), np.array([True]))
    assert not live_at(costmap, -0.5, 0.01), "a return beyond it proves the cell free"
    assert live_at(costmap, 0.5, 0.01), "the new hit is marked"
    # a hit that falls in the obstacle's own cell (the same object seen again) keeps it
    costmap.update_from_scan((-1.5, 0.01), np.array([[0.51, 0.02]]), np.array([True]))
    assert live_at(costmap, 0.5, 0.01)


def test_a_beam_grazing_a_cell_corner_does_not_clear_it():
    costmap = Costmap(room(), CostmapConfig())
    costmap.update_from_scan((-1.5, 0.025), np.array([[0.025, 0.025]]), np.array([True]))  # cell centre
    assert live_at(costmap, 0.025, 0.025)
    # beams crossing the cell's corner 0.027-0.032 m from its centre (x + y = k), each hitting beyond
    for k in np.linspace(0.09, 0.0965, 8):
        start = -1.0 + 0.013 * k / 0.0965  # vary where the samples fall
        costmap.update_from_scan((start, k - start), np.array([[1.0, k - 1.0]]), np.array([True]))
    assert live_at(costmap, 0.025, 0.025)
    # straight through its centre
    costmap.update_from_scan((-1.5, 0.025), np.array([[1.9, 0.025]]), np.array([True]))
    assert not live_at(costmap, 0.025, 0.025)


def test_clear_live_recovery_keeps_the_obstacles_the_robot_cannot_see():
    costmap = Costmap(room(), CostmapConfig(obstacle_depth=0.0))
    costmap.update_from_scan((-1.5, 0.0), np.array([[-1.1, 0.21], [0.5, 0.81]]), np.array([True, True]))
    assert live_at(costmap, -1.1, 0.21) and live_at(costmap, 0.5, 0.81)
    recoveries = RecoverySequence(RecoveryConfig(behaviours=("clear_live",), max_attempts=1), costmap)
    assert recoveries.begin((-1.2, 0.0, 0.0)) == "clear_live"
    assert recoveries.step((-1.2, 0.0, 0.0)) == (0.0, 0.0, True)
    assert live_at(costmap, -1.1, 0.21), "0.23 m from the robot: in the blind zone, it must stay"
    assert not live_at(costmap, 0.5, 0.81), "1.9 m away: the camera can see it again"
    assert costmap.live.sum() == 1


def test_back_off_works_from_contact_and_goes_away_from_the_obstacle():
    for obstacle_x, expected_sign in [(0.16, -1.0), (-0.11, 1.0)]:  # ahead: reverse; behind: forward
        costmap = Costmap(room(), CostmapConfig(obstacle_depth=0.0))
        seen_from = (math.copysign(1.5, obstacle_x), 0.0)  # seen before, from afar
        costmap.update_from_scan(seen_from, np.array([[obstacle_x, 0.0]]), np.array([True]))
        pose = (0.0, 0.0, 0.0)
        start_clearance = float(costmap.clearance_at([0.0], [0.0])[0])
        assert start_clearance < ROBOT_RADIUS, "in contact: the controller's check refuses every move"
        recoveries = RecoverySequence(RecoveryConfig(), costmap)
        assert recoveries.begin(pose) == "back_off", "a robot in contact backs off before anything else"
        travelled = 0.0
        for _ in range(100):
            linear, angular, done = recoveries.step(pose)
            if done:
                break
            assert math.copysign(1.0, linear) == expected_sign and angular == 0.0
            pose = (pose[0] + linear * 0.1, pose[1], 0.0)
            travelled += abs(linear) * 0.1
        assert done
        assert abs(travelled - RecoveryConfig().back_off_distance) < 0.011
        assert (
            float(costmap.clearance_at([pose[0]], [pose[1]])[0]) > start_clearance + 0.09
        )  # 0.15 m, to a cell


def test_a_gap_narrower_than_the_robot_beside_a_seen_well_is_never_planned_through():
    grid = room()
    well = (0.0, -1.0)  # surface at y = -1.12; the wall face at -1.4: a 0.28 m gap
    truth = with_well(grid, *well)
    costmap = Costmap(grid, CostmapConfig())
    planner = GlobalPlanner(PlannerConfig())
    pose = (-1.0, -1.15, 0.0)
    kinect_scan(truth, costmap, pose)
    plan = planner.plan(costmap, pose[:2], (1.0, -1.15))
    beside = np.abs(plan.path[:, 0] - well[0]) < 0.05
    assert beside.any() and np.all(plan.path[beside, 1] > well[1] + WELL_RADIUS + ROBOT_RADIUS), (
        "the plan must go round the north side of the well"
    )
    rows, cols = np.nonzero(costmap.live)
    xs, ys = grid.cell_to_world(rows, cols)
    on_well = truth.data[rows, cols] == OCCUPIED
    xs, ys = xs[on_well], ys[on_well]  # the marks behind the well (obstacle_depth) may be cleared later
    assert len(xs) >= 3
    # the robot now stands close in front of the well (0.33 m from the camera: NaN), then beside it
    for pose in [(-0.55, -1.0, 0.0), (-0.55, -1.0, 0.8), (-0.3, -0.6, 0.0), (0.0, -0.6, 0.0)]:
        kinect_scan(truth, costmap, pose)
        live = costmap.live[grid.world_to_cell(xs, ys)]
        assert live.sum() == len(xs), f"from {pose} the blind zone erased {len(xs) - live.sum()} marks"
    plan = planner.plan(costmap, (-0.4, -1.2), (0.4, -1.2))
    beside = np.abs(plan.path[:, 0] - well[0]) < 0.05
    assert np.all(plan.path[beside, 1] > well[1] + WELL_RADIUS + ROBOT_RADIUS)


def drive(
    truth: OccupancyGrid,
    grid: OccupancyGrid,
    pose,
    goals,
    seconds=90.0,
    dt=0.1,
    config=None,
    seen_from=(),
    controller: ControllerConfig | None = None,
    after_scan=None,
):
    """Navigator (`config`, default NavigatorConfig(); `controller`, default ControllerConfig()) +
    unicycle + synthetic Kinect at 10 Hz over `goals`, after scans from the poses `seen_from`;
    `after_scan(costmap, pose)` is called after each scan of the drive; (statuses, true poses)."""
    costmap = Costmap(grid, CostmapConfig())
    for seen in seen_from:
        kinect_scan(truth, costmap, seen)
    nav = Navigator(
        config or NavigatorConfig(),
        costmap,
        GlobalPlanner(PlannerConfig()),
        LocalController(controller or ControllerConfig()),
        RecoverySequence(RecoveryConfig(), costmap),
    )
    statuses, poses, t = [], [pose], 0.0
    for goal in goals:
        kinect_scan(truth, costmap, pose)
        step = nav.set_goal(goal, pose, t)
        end = t + seconds
        while step.status not in (SUCCEEDED, ABORTED) and t < end:
            kinect_scan(truth, costmap, pose)
            if after_scan is not None:
                after_scan(costmap, pose)
            step = nav.step(pose, t)
            yaw = pose[2] + step.angular * dt
            pose = (
                pose[0] + step.linear * dt * math.cos(yaw),
                pose[1] + step.linear * dt * math.sin(yaw),
                float(normalize_angle(yaw)),
            )
            poses.append(pose)
            t += dt
        statuses.append((step.status, step.message))
    return statuses, np.array(poses)


def test_a_drive_past_a_well_off_the_static_map_never_touches_it():
    grid = room()
    for well in [(0.0, -0.95), (0.0, -0.75), (0.3, 0.0)]:  # gaps to the wall 0.33 and 0.53 m; open room
        truth = with_well(grid, *well)
        # the straight line from goal to goal runs through the well, and back
        goals = [(1.4, well[1] - 0.05, 0.0), (-1.4, well[1] + 0.05, math.pi), (1.4, well[1], 0.0)]
        statuses, poses = drive(truth, grid, (-1.4, well[1], 0.0), goals)
        assert all(s == SUCCEEDED for s, _ in statuses), (well, statuses)
        gap = np.hypot(poses[:, 0] - well[0], poses[:, 1] - well[1]).min() - WELL_RADIUS - ROBOT_RADIUS
        assert gap > 0.02, f"well {well}: the disc came within {gap:.3f} m of the well's surface"


def test_a_well_beside_the_leg_after_a_bend_is_seen_before_the_robot_is_near_it():
    """nav_wells on gen_8: the robot came south through a gap and the plan bent west, past a well
    0.2 m south of the west leg; the arc round the bend kept the well 35-60 deg off the camera's
    axis until 0.48 m (the blind range is 0.45 m), and with the planner's replanning at 1 Hz the
    robot touched it in 2 of 9 runs. Looking along the path before the bend sees it from 1 m."""
    from erazem_world.loader import load_world
    from erazem_world.maps import world_occupancy

    world = load_world(Path(__file__).resolve().parents[1] / "worlds" / "gen_8.yaml")
    grid = world_occupancy(world)
    well = next((c.x, c.y) for c in world.cylinders if c.colour == "yellow")  # (1.175, -1.425)
    truth = with_well(grid, *well)
    start, goal = (
        (0.95, -0.13, -0.73),
        (0.475, -1.105, math.pi),
    )  # from nav_wells' drive, 1.3 m before the gap

    def drive_past(controller: ControllerConfig) -> tuple[float, float]:
        """(the well's surface distance when first marked live, the disc's closest approach)."""
        first_seen = []

        def watch(costmap: Costmap, pose) -> None:
            if not first_seen and live_at(costmap, *well):
                first_seen.append(math.hypot(pose[0] - well[0], pose[1] - well[1]) - WELL_RADIUS)

        statuses, poses = drive(
            truth, grid, start, [goal], seconds=60.0, controller=controller, after_scan=watch
        )
        assert statuses[0][0] == SUCCEEDED, statuses
        gap = np.hypot(poses[:, 0] - well[0], poses[:, 1] - well[1]).min() - WELL_RADIUS - ROBOT_RADIUS
        return first_seen[0], float(gap)

    seen_from, gap = drive_past(ControllerConfig())
    assert seen_from > 0.85 and gap > 0.05, f"looking: seen from {seen_from:.2f} m, came within {gap:.3f} m"
    arc_seen_from, _ = drive_past(ControllerConfig(view_half_angle=math.pi, view_resume_angle=math.pi))
    assert arc_seen_from < 0.7, (
        f"the arc alone saw the well from {arc_seen_from:.2f} m: the test no longer tests"
    )


def door_room() -> OccupancyGrid:
    """room() split at x = 0 by a 0.1 m wall with a door from y = -0.3 to 0.5."""
    grid = room()
    rows, cols = np.indices(grid.data.shape)
    cx, cy = grid.cell_to_world(rows, cols)
    data = grid.data.copy()
    data[(np.abs(cx) < 0.05) & ((cy < -0.3) | (cy > 0.5))] = OCCUPIED
    return OccupancyGrid(data, RES, origin_x=-2.0, origin_y=-1.5)


@pytest.mark.parametrize("squeeze", [True, False])
def test_a_door_half_shut_by_a_well_is_squeezed_through_keeping_clear_of_it(squeeze):
    """gen_1024: a well beside the only door to Gargamel left a gap the world validator passes but
    the live marks (a cell off the surface, plus live_padding) shut; the robot tried for 151 s.
    Here the well leaves 0.63 m of the 0.8 m door: with live_padding no plan fits, without it one
    does, and the robot goes through clear of the well and the jamb."""
    grid = door_room()
    well = (0.0, 0.45)
    truth = with_well(grid, *well)
    seen_from = [(-1.0, 0.1, 0.0), (-1.0, -0.3, 0.3), (-1.0, 0.6, -0.4)]
    costmap = Costmap(grid, CostmapConfig())
    for pose in seen_from:
        kinect_scan(truth, costmap, pose)
    with pytest.raises(PlanningError, match="unreachable"):
        GlobalPlanner(PlannerConfig()).plan(costmap, (-1.0, 0.1), (1.0, 0.0))
    config = NavigatorConfig(squeeze_past_live=squeeze)
    nav = Navigator(
        config,
        costmap,
        GlobalPlanner(PlannerConfig()),
        LocalController(ControllerConfig()),
        RecoverySequence(RecoveryConfig(), costmap),
    )
    first = nav.set_goal((1.0, 0.0, 0.0), seen_from[-1], 0.0).message
    if not squeeze:
        assert first.startswith("recovery: clear_live") and "unreachable" in nav.notes[0], nav.notes
        return
    assert first.startswith("squeezing past what the camera saw: with 0.05 m more room"), first
    statuses, poses = drive(
        truth, grid, seen_from[-1], [(1.0, 0.0, 0.0)], seconds=120.0, config=config, seen_from=seen_from
    )
    assert statuses[0][0] == SUCCEEDED, statuses
    gap = np.hypot(poses[:, 0] - well[0], poses[:, 1] - well[1]).min() - WELL_RADIUS - ROBOT_RADIUS
    assert gap > 0.03, f"the disc came within {gap:.3f} m of the well's surface"
    in_door = np.abs(poses[:, 0]) < 0.1
    assert in_door.any() and (poses[in_door, 1] - ROBOT_RADIUS).min() > -0.3 + 0.03, "clear of the jamb"


def test_the_view_without_live_padding_follows_the_live_layer():
    costmap = Costmap(room(), CostmapConfig())
    narrow = costmap.without_live_padding()
    assert narrow.config.live_padding == 0.0 and costmap.without_live_padding() is narrow
    costmap.update_from_scan((-1.5, 0.025), np.array([[-0.5, 0.025]]), np.array([True]))
    assert live_at(narrow, -0.5, 0.025), "the view shares the live layer"
    at = ([-0.5], [0.4])
    padded, unpadded = float(costmap.clearance_at(*at)[0]), float(narrow.clearance_at(*at)[0])
    assert unpadded - padded == pytest.approx(0.05, abs=1e-9)
    costmap.clear_live()
    assert not narrow.live.any() and float(narrow.clearance_at(*at)[0]) > unpadded, "its caches follow too"


def test_a_well_first_met_from_close_by_is_not_driven_into():
    grid = room()
    well = (0.0, 0.0)
    truth = with_well(grid, *well)
    # 0.06 m beside the well, facing away from it (never seen); the goal lies straight through it.
    # Turning round, the camera meets it at 0.14 m: NaN only, yet it must not be driven into.
    statuses, poses = drive(truth, grid, (-0.36, 0.0, math.pi), [(1.2, 0.0, 0.0)])
    assert statuses[0][0] == SUCCEEDED, statuses
    gap = np.hypot(poses[:, 0] - well[0], poses[:, 1] - well[1]).min() - WELL_RADIUS - ROBOT_RADIUS
    assert gap > 0.0, f"the disc came within {gap:.3f} m of the well's surface"


def test_a_blind_beam_onto_a_well_seen_before_adds_no_marks_in_front_of_it():
    grid = room()
    truth = with_well(grid, 0.45, 0.0)
    costmap = Costmap(grid, CostmapConfig())
    kinect_scan(truth, costmap, (-0.6, 0.0, 0.0))  # 0.8 m from the camera: hits, marked
    marked = costmap.live.copy()
    assert marked.sum() >= 3
    kinect_scan(truth, costmap, (0.0, 0.0, 0.0))  # now 0.23 m: NaN, explained by the marks
    added = costmap.live & ~marked
    assert not added.any(), f"{int(added.sum())} cells marked in front of the well"
    assert float(costmap.clearance_at([0.0], [0.0])[0]) >= CostmapConfig().inscribed_radius


@pytest.mark.parametrize(
    "well, offset, start",
    [
        ((0.0, -0.6), (-0.28, -0.13), (1.2, -0.3, math.pi)),
        ((0.0, -1.0), (-0.28, -0.13), (1.0, -1.0, math.pi)),
        ((0.0, -1.0), (-0.25, -0.18), (1.0, -1.2, math.pi)),
        ((0.3, -0.9), (-0.25, -0.18), (1.0, -1.0, math.pi)),
    ],
)
def test_a_goal_beside_the_unseen_back_of_a_well_is_moved_off_it(well, offset, start):
    """Issue 11's drive: the goal (0.02, -1.93) lies 0.19 m from the black well's far side.

    Coming round the well, the camera only ever sees its near face; a goal
    accepted as given puts the disc within centimetres of the well (in the
    simulator it touched it). The goal must be moved off, with the reason.
    """
    grid = room()
    truth = with_well(grid, *well)
    goal = (well[0] + offset[0], well[1] + offset[1], math.pi)
    assert math.hypot(*offset) - WELL_RADIUS < ROBOT_RADIUS + 0.02
    statuses, poses = drive(truth, grid, start, [goal])
    assert statuses[0][0] == SUCCEEDED, statuses
    assert "too close to an obstacle" in statuses[0][1], statuses
    gap = np.hypot(poses[:, 0] - well[0], poses[:, 1] - well[1]).min() - WELL_RADIUS - ROBOT_RADIUS
    assert gap > 0.08, f"the disc came within {gap:.3f} m of the well's surface"


def test_cells_right_behind_a_hit_are_marked_and_a_later_beam_beside_them_clears_the_tail():
    costmap = Costmap(room(), CostmapConfig(obstacle_depth=0.25))
    costmap.update_from_scan((-1.5, 0.025), np.array([[-0.5, 0.025]]), np.array([True]))
    assert live_at(costmap, -0.5, 0.025) and live_at(costmap, -0.3, 0.025), "unseen, not free"
    assert not live_at(costmap, -0.2, 0.025), "only obstacle_depth behind the hit"
    # a beam from the side passes through the tail and hits the wall: the tail is free
    costmap.update_from_scan((-0.275, -1.0), np.array([[-0.275, 1.38]]), np.array([True]))
    assert not live_at(costmap, -0.275, 0.025) and live_at(costmap, -0.5, 0.025)
    # a beam without a return marks no depth
    before = costmap.live.sum()
    costmap.update_from_scan((-1.5, 0.5), np.array([[0.0, 0.5]]), np.array([False]))
    assert costmap.live.sum() == before


def test_clearance_is_the_gap_to_the_obstacle_cells_edge_wherever_the_robot_stands_in_its_cell():
    """A one-cell (thin) wall ending in the room: the clearance the controller checks is within 1.2 cm of
    the true gap to the wall cells at any point 0.1-0.5 m from it (it was measured centre to centre in the robot's cell,
    up to 6 cm more than the true gap, and the robot clipped thin wall ends)."""
    res = 0.05
    data = np.zeros((60, 60), dtype=np.int8)
    data[30, 10:35] = OCCUPIED  # a thin wall from x = 0.5 to 1.75 m at y = 1.5-1.55 m
    costmap = Costmap(OccupancyGrid(data, res), CostmapConfig())
    rng = np.random.default_rng(3)
    xs, ys = rng.uniform(0.6, 2.4, 2000), rng.uniform(1.0, 2.0, 2000)
    rows, cols = np.nonzero(data == OCCUPIED)
    gap_x = np.maximum(np.abs(xs[:, None] - (cols + 0.5) * res) - res / 2, 0.0)
    gap_y = np.maximum(np.abs(ys[:, None] - (rows + 0.5) * res) - res / 2, 0.0)
    truth = np.hypot(gap_x, gap_y).min(axis=1)
    clearance = costmap.clearance_at(xs, ys)
    deciding = (truth > 0.1) & (truth < 0.5)  # where the controller's check (0.21 m) decides
    assert np.abs(clearance - truth)[deciding].max() <= 0.012
    assert costmap.clearance_at([1.0], [1.525])[0] == 0.0  # in the wall


def test_phantoms_from_a_kidnapped_pose_are_cleared_when_the_localiser_doubts_it():
    """The robot is carried 1 m to (0.5, 0.5) facing a well; the estimate still says (0.5, -0.5).
    Its scans mark the well 1 m off where nothing stands; the re-spread (sd 0.7 m) clears them,
    scans change nothing while unsure, and once sure again the real well is marked."""
    truth = with_well(room(), 1.2, 0.5)
    costmap = Costmap(room(), CostmapConfig())
    true_pose, believed = (0.5, 0.5, 0.0), (0.5, -0.5, 0.0)
    assert costmap.set_pose_sd(0.03, 0.0, believed[:2]) is None
    for _ in range(3):  # what the camera sees at the true pose, put where the estimate says
        sx, sy = true_pose[0] + CAMERA_AHEAD, true_pose[1]
        angles = np.linspace(-FOV / 2, FOV / 2, 80)
        ranges = cast_ranges(truth, (sx, sy, 0.0), angles, KINECT_MAX)
        local, hit, blind = scan_beams(ranges, angles, KINECT_MIN, KINECT_MAX, costmap.config.raytrace_range)
        ends = local + [believed[0] + CAMERA_AHEAD, believed[1]]
        costmap.update_from_scan((believed[0] + CAMERA_AHEAD, believed[1]), ends, hit, blind)
    assert live_at(costmap, 1.1, -0.5), "the well was not marked where the wrong estimate put it"
    cleared = costmap.set_pose_sd(0.7, 2.0, believed[:2])
    assert cleared and cleared > 0 and not costmap.live.any()
    kinect_scan(truth, costmap, believed)  # still unsure: nothing is marked
    assert not costmap.live.any()
    assert costmap.set_pose_sd(0.6, 2.5, believed[:2]) is None  # still unsure: no second clear
    assert costmap.set_pose_sd(0.05, 3.0, (-1.0, 0.0)) is None  # sure again at the wrong place, 1.5 m west
    kinect_scan(truth, costmap, (-1.0, 0.0, 0.0))  # a scan 2.9 m down the room: the far wall is not marked
    kinect_scan(truth, costmap, (-1.0, 0.0, math.pi / 2))  # the north wall 1.4 m away: no live cells there
    costmap.live[costmap.grid.world_to_cell(0.3, -1.0)] = True  # a mark made from the wrong pose, 1.4 m off
    costmap.live[costmap.grid.world_to_cell(-1.3, 0.4)] = True  # one beside the robot, where it cannot see
    assert costmap.set_pose_sd(0.04, 5.0, (-1.0, 0.0)) is None, "cleared before live_settle_s"
    assert costmap.set_pose_sd(0.04, 7.1, (-1.0, 0.0)) >= 1, (
        "nothing cleared live_settle_s after relocalising"
    )
    assert not live_at(costmap, 0.3, -1.0) and live_at(costmap, -1.3, 0.4)
    assert costmap.set_pose_sd(0.04, 9.0, (-1.0, 0.0)) is None  # once only
    kinect_scan(truth, costmap, true_pose)
    assert live_at(costmap, 1.1, 0.5) and not live_at(costmap, 1.1, -0.5)
