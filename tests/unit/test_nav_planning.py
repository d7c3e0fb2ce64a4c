"""Costmap, global planner, controller, recovery and the navigator on synthetic maps."""

import math
import time

import numpy as np
import pytest

from erazem_geometry.grid import OCCUPIED, OccupancyGrid
from erazem_geometry.transforms import normalize_angle
from navigation.costmap import INSCRIBED, LETHAL, Costmap, CostmapConfig
from navigation.global_planner import GlobalPlanner, PlannerConfig, PlanningError
from navigation.local_controller import ControllerConfig, LocalController
from navigation.navigator import ABORTED, SUCCEEDED, Navigator, NavigatorConfig, distance_to_go
from navigation.recovery import RecoveryConfig, RecoverySequence

RES = 0.05


def two_rooms() -> OccupancyGrid:
    """6 x 4 m: two rooms joined by a 1 m door, plus a closed 1 x 1 m box in the right room."""
    data = np.zeros((80, 120), dtype=np.int8)
    data[:2, :] = data[-2:, :] = OCCUPIED
    data[:, :2] = data[:, -2:] = OCCUPIED
    data[:, 59:61] = OCCUPIED
    data[30:50, 59:61] = 0  # the door, y in [-0.5, 0.5)
    data[50:72, 90:92] = data[50:72, 110:112] = OCCUPIED  # the closed box
    data[50:52, 90:112] = data[70:72, 90:112] = OCCUPIED
    return OccupancyGrid(data, RES, origin_x=-3.0, origin_y=-2.0)


def big_map(size_m=20.0) -> OccupancyGrid:
    """A 20 x 20 m maze of long walls with gaps at alternating ends."""
    cells = int(size_m / RES)
    data = np.zeros((cells, cells), dtype=np.int8)
    data[:2, :] = data[-2:, :] = OCCUPIED
    data[:, :2] = data[:, -2:] = OCCUPIED
    for i, col in enumerate(range(40, cells - 20, 40)):
        if i % 2 == 0:
            data[: cells - 30, col : col + 2] = OCCUPIED
        else:
            data[30:, col : col + 2] = OCCUPIED
    return OccupancyGrid(data, RES)


def make_navigator(grid):
    costmap = Costmap(grid, CostmapConfig())
    nav = Navigator(
        NavigatorConfig(),
        costmap,
        GlobalPlanner(PlannerConfig()),
        LocalController(ControllerConfig()),
        RecoverySequence(RecoveryConfig(), costmap),
    )
    return nav, costmap


def simulate(nav, costmap, pose, goal, seconds=60.0, dt=0.1):
    """Unicycle kinematics driven by the navigator; returns (final step, pose, min clearance)."""
    step = nav.set_goal(goal, pose, 0.0)
    min_clear = math.inf
    t = 0.0
    while step.status not in (SUCCEEDED, ABORTED) and t < seconds:
        step = nav.step(pose, t)
        x, y, yaw = pose
        yaw = yaw + step.angular * dt
        pose = (
            x + step.linear * dt * math.cos(yaw),
            y + step.linear * dt * math.sin(yaw),
            float(normalize_angle(yaw)),
        )
        min_clear = min(
            min_clear, float(costmap.grid.wall_distance[costmap.grid.world_to_cell(pose[0], pose[1])])
        )
        t += dt
    return step, pose, min_clear, t


def test_costmap_inflates_by_robot_radius_with_decay():
    costmap = Costmap(two_rooms(), CostmapConfig())
    costs = costmap.costs
    row = 40  # y = 0: through the door row
    assert costs[row, 0] == LETHAL
    assert costs[row, 4] == INSCRIBED  # 0.15 m from the wall cell: closer than the robot radius
    near, far = costs[20, 7], costs[20, 14]  # 0.3 m and 0.65 m from the left wall
    assert 0 < near < INSCRIBED and far == 0
    assert costs[20, 6] > costs[20, 7] > costs[20, 8]


def test_live_layer_marks_hits_and_raytracing_clears_them():
    costmap = Costmap(two_rooms(), CostmapConfig())
    assert costmap.traversable()[costmap.grid.world_to_cell(-1.5, 0.0)]
    costmap.update_from_scan((-2.5, 0.0), np.array([[-1.5, 0.0]]), np.array([True]))
    assert not costmap.traversable()[costmap.grid.world_to_cell(-1.5, 0.0)]
    costmap.update_from_scan((-2.5, 0.0), np.array([[-0.5, 0.0]]), np.array([True]))
    assert costmap.traversable()[costmap.grid.world_to_cell(-1.5, 0.0)], "a beam through it must clear it"
    costmap.update_from_scan((-2.5, 0.0), np.array([[-2.5, 1.95]]), np.array([True]))
    assert not costmap.live.any() or not costmap.live[costmap.grid.world_to_cell(-2.5, 1.95)], (
        "walls stay static"
    )


def test_plan_goes_through_the_door_and_keeps_clear():
    grid = two_rooms()
    costmap = Costmap(grid, CostmapConfig())
    plan = GlobalPlanner(PlannerConfig()).plan(costmap, (-2.0, 1.0), (2.0, -1.2))
    assert plan.snapped_by == 0.0
    assert plan.path[0] == pytest.approx([-2.0, 1.0], abs=RES)
    assert plan.path[-1] == pytest.approx([2.0, -1.2])
    clearance = grid.wall_distance[grid.world_to_cell(plan.path[:, 0], plan.path[:, 1])]
    assert clearance.min() >= 0.2
    door = plan.path[np.argmin(np.abs(plan.path[:, 0]))]
    assert abs(door[1]) < 0.15, "the cost gradient keeps the path in the middle of the door"
    steps = np.hypot(*np.diff(plan.path, axis=0).T)
    assert steps[:-1].max() <= RES * math.sqrt(2) + 1e-9  # 8-connected cells, then the exact goal
    assert 4.0 < steps.sum() < 6.0


def test_goals_in_walls_off_the_map_or_walled_off_are_refused_with_a_reason():
    costmap = Costmap(two_rooms(), CostmapConfig())
    planner = GlobalPlanner(PlannerConfig())
    with pytest.raises(PlanningError, match="inside an obstacle") as err:
        planner.plan(costmap, (-2.0, 1.0), (0.0, 1.5))
    assert err.value.static
    with pytest.raises(PlanningError, match="outside the map"):
        planner.plan(costmap, (-2.0, 1.0), (5.0, 0.0))
    with pytest.raises(PlanningError, match="unreachable") as err:
        planner.plan(costmap, (-2.0, 1.0), (2.0, 1.05))  # inside the closed box
    assert err.value.static


def test_goal_close_to_a_wall_is_moved_to_the_nearest_reachable_pose():
    costmap = Costmap(two_rooms(), CostmapConfig())
    plan = GlobalPlanner(PlannerConfig()).plan(costmap, (-2.0, 1.0), (-2.85, -1.0))  # 0.1 m from the wall
    # to robot radius + padding + goal_snap_margin (0.28 m) from the wall cells: 0.15-0.3 m further in
    assert 0.15 <= plan.snapped_by < 0.35, plan.snapped_by
    assert plan.goal_xy[0] > -2.85
    assert costmap.traversable()[costmap.grid.world_to_cell(*plan.goal_xy)]
    assert (
        costmap.clearance_at(*plan.goal_xy)
        >= CostmapConfig().inscribed_radius + PlannerConfig().goal_snap_margin
    )


def test_planning_time_on_a_20_m_map():
    grid = big_map()
    costmap = Costmap(grid, CostmapConfig())
    planner = GlobalPlanner(PlannerConfig())
    costmap.refresh()
    start = time.perf_counter()
    plan = planner.plan(costmap, (1.0, 1.0), (19.0, 19.0))
    elapsed = time.perf_counter() - start
    assert len(plan.path) > 500
    assert elapsed < 0.5


def test_controller_turns_in_place_then_drives_within_limits_and_stops_for_obstacles():
    grid = two_rooms()
    costmap = Costmap(grid, CostmapConfig())
    controller = LocalController(ControllerConfig())
    path = np.column_stack([np.linspace(-2.0, -1.0, 21), np.zeros(21)])
    behind = controller.compute((-2.0, 0.0, math.pi), path, 0.0, costmap)
    assert behind.state == "turning" and behind.linear == 0.0 and abs(behind.angular) <= 1.2
    ahead = controller.compute((-2.0, 0.0, 0.05), path, 0.0, costmap)
    assert ahead.state == "following" and 0.2 < ahead.linear <= 0.3 and abs(ahead.angular) < 0.5
    costmap.update_from_scan((-2.0, 0.0), np.array([[-1.75, 0.0]]), np.array([True]))
    blocked = controller.compute((-2.0, 0.0, 0.0), path, 0.0, costmap)
    assert blocked.state == "blocked" and blocked.linear == 0.0
    at_goal = controller.compute((-1.0, 0.0, 1.0), path, 0.0, costmap)
    assert at_goal.state == "rotating_to_goal" and at_goal.angular < 0
    jittered = controller.compute((-1.1, 0.0, 1.0), path, 0.0, costmap)
    assert jittered.state == "rotating_to_goal", "position reached stays reached while turning"
    assert controller.compute((-1.0, 0.0, 0.05), path, 0.0, costmap).state == "arrived"
    controller.reset()
    assert controller.compute((-1.1, 0.0, 0.0), path, 0.0, costmap).state == "following"


def test_reached_position_is_released_when_the_plan_end_moves():
    """The navigator snaps a goal off an obstacle seen while the robot turned at it (CI: nav_wells
    reported 'going to the nearest reachable pose' 0.22 m away and stopped 0.26 m from it)."""
    costmap = Costmap(two_rooms(), CostmapConfig())
    controller = LocalController(ControllerConfig())
    path = np.column_stack([np.linspace(-2.0, -1.0, 21), np.zeros(21)])
    assert controller.compute((-1.0, 0.0, 1.0), path, 0.0, costmap).state == "rotating_to_goal"
    jittered = np.vstack([path, [[-1.0, 0.1]]])  # the end 10 cm off, the robot 14 cm: still reached
    assert controller.compute((-1.1, 0.0, 1.0), jittered, 0.0, costmap).state == "rotating_to_goal"
    snapped = np.vstack([path, [[-0.8, 0.0]]])  # the end moved 0.2 m
    assert controller.compute((-1.0, 0.0, 0.0), snapped, 0.0, costmap).state == "following"
    assert controller.compute((-0.8, 0.0, 0.0), snapped, 0.0, costmap).state == "arrived"


def l_corridor(width_m: float) -> OccupancyGrid:
    """4 x 4 m of wall but an L-shaped passage `width_m` wide: east-west at y in [1.5, 1.5 + width),
    x in [1.5, 3.5), turning south down to y = 0.5."""
    data = np.full((80, 80), OCCUPIED, dtype=np.int8)
    cells = int(round(width_m / RES))
    data[30 : 30 + cells, 30:70] = 0
    data[10 : 30 + cells, 30 : 30 + cells] = 0
    return OccupancyGrid(data, RES)


def test_a_bend_barely_wider_than_the_robot_is_driven_by_hugging_the_path():
    """gen_1036: 137 s of 'blocked' between a wall end and a cube. The free band for the robot's
    centre is 9 cm wide; the arc to the full-lookahead carrot cuts the bend's inner corner into
    inscribed space, an arc to a nearer carrot follows the plan round it."""
    middle = 1.5 + 0.55 / 2
    start, goal = (3.2, middle, math.pi), (middle, 0.8, -math.pi / 2)
    nav, costmap = make_navigator(l_corridor(0.55))
    step, pose, min_clear, t = simulate(nav, costmap, start, goal, seconds=60.0)
    assert step.status == SUCCEEDED, f"{step.status} at {np.round(pose, 2)} after {t:.0f} s: {nav.notes}"
    assert t < 20.0 and not any("recovery" in note for note in nav.notes), nav.notes
    assert min_clear >= costmap.config.robot_radius, f"came within {min_clear:.3f} m of a wall"
    stiff = Navigator(
        NavigatorConfig(),
        costmap,
        GlobalPlanner(PlannerConfig()),
        LocalController(ControllerConfig(hug_lookahead_fractions=(1.0,))),
        RecoverySequence(RecoveryConfig(), costmap),
    )
    simulate(stiff, costmap, start, goal, seconds=60.0)
    assert "blocked by an obstacle" in stiff.notes, "the passage no longer blocks the full-lookahead arc"


def test_robot_inside_inflation_may_move_away_or_along_but_not_creep_closer():
    costmap = Costmap(two_rooms(), CostmapConfig())
    controller = LocalController(ControllerConfig())
    pose_near_wall = (-2.78, 1.0, math.pi)  # 0.12 m from the left wall's surface, facing it
    assert not controller.trajectory_is_safe(pose_near_wall, 0.05, 0.0, costmap)
    assert controller.trajectory_is_safe((-2.78, 1.0, 0.0), 0.05, 0.0, costmap)  # away
    assert controller.trajectory_is_safe((-2.78, 1.0, math.pi / 2), 0.05, 0.0, costmap)  # along


def test_navigator_reaches_a_goal_in_the_other_room_without_touching_walls():
    nav, costmap = make_navigator(two_rooms())
    step, pose, min_clear, t = simulate(nav, costmap, (-2.0, 1.0, 0.0), (2.0, -1.2, -1.0))
    assert step.status == SUCCEEDED, step.message
    assert math.hypot(pose[0] - 2.0, pose[1] + 1.2) < 0.1
    assert abs(normalize_angle(pose[2] + 1.0)) < 0.15
    assert min_clear > 0.18
    assert t < 40.0


def test_navigator_aborts_unreachable_goal_at_once_and_gives_up_when_blocked():
    nav, costmap = make_navigator(two_rooms())
    step = nav.set_goal((2.0, 1.05, 0.0), (-2.0, 1.0, 0.0), 0.0)
    assert step.status == ABORTED and "unreachable" in step.message
    nav, costmap = make_navigator(two_rooms())
    wall = np.column_stack([np.full(30, -0.2), np.linspace(-0.75, 0.75, 30)])
    nav.set_goal((2.0, 0.0, 0.0), (-2.0, 0.0, 0.0), 0.0)
    t, step, pose = 0.0, None, (-2.0, 0.0, 0.0)
    while t < 200.0:
        costmap.update_from_scan(
            (pose[0], pose[1]), wall, np.ones(len(wall), dtype=bool)
        )  # a person in the door
        step = nav.step(pose, t)
        if step.status != "active":
            break
        yaw = pose[2] + step.angular * 0.1
        pose = (pose[0] + step.linear * 0.1 * math.cos(yaw), pose[1] + step.linear * 0.1 * math.sin(yaw), yaw)
        t += 0.1
    assert step.status == ABORTED, "a permanently blocked door must end in abort, not hang"
    assert "recovery" in step.message or "gave up" in step.message
    assert nav.recoveries.attempts == RecoveryConfig().max_attempts


def hairpin() -> OccupancyGrid:
    """7 x 2.4 m with a 6 m wall down the middle from the west wall: the two halves meet only at
    the east end."""
    data = np.zeros((48, 140), dtype=np.int8)
    data[:2, :] = data[-2:, :] = OCCUPIED
    data[:, :2] = data[:, -2:] = OCCUPIED
    data[23:25, :120] = OCCUPIED
    return OccupancyGrid(data, RES)


def test_progress_is_measured_along_the_plan_not_on_the_straight_line():
    """The goal is 1.3 m away across the wall, 12 m by the way round: the first 20 s lead away
    from it. No recovery may start (gen_1065 lost 60 s per approach like that), and the goal is
    reached in the time the way takes."""
    nav, costmap = make_navigator(hairpin())
    step, pose, min_clear, t = simulate(nav, costmap, (0.6, 0.6, 0.0), (0.6, 1.8, 0.0), seconds=120.0)
    assert step.status == SUCCEEDED, step.message
    assert not any("no progress" in note for note in nav.notes), nav.notes
    leg = np.linspace(0.0, 1.0, 61)[:, None]
    corner = np.vstack([leg * [3.0, 0.0], [3.0, 0.0] + leg * [0.0, 4.0]])  # points 5-7 cm apart
    assert distance_to_go(corner, (1.0, 0.5)) == pytest.approx(6.5, abs=0.01)
    assert t < 80.0
