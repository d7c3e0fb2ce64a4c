"""Smart exploration (movement.exploration, movement.coverage) on synthetic, default and generated maps."""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import ndimage

from erazem_geometry.grid import OCCUPIED, UNKNOWN, OccupancyGrid
from erazem_geometry.walls import surface_mask
from erazem_ros.params import load_config, unknown_keys
from erazem_world import load_world, parse_world
from erazem_world.generator import generate_world_data
from erazem_world.maps import world_occupancy
from movement.coverage import camera_hits, coverage, detectable_wall_fronts, visible_cells, wall_fronts
from movement.exploration import (
    ExplorationConfig,
    geodesics,
    grid_baseline_goals,
    look_arcs,
    plan_exploration,
    reachable_region,
    tour_from,
    tour_length,
    wall_detection_coverage,
)
from navigation.costmap import Costmap, CostmapConfig
from navigation.global_planner import GlobalPlanner, PlannerConfig

REPO = Path(__file__).resolve().parents[2]
CONFIG_YAML = REPO / "catkin_ws" / "src" / "movement" / "config" / "exploration.yaml"
PLANNER_YAML = REPO / "catkin_ws" / "src" / "navigation" / "config" / "planner.yaml"
RESOLUTION = 0.05
GENERATED_SEEDS = range(100, 120)
CONFIG = ExplorationConfig()


def rooms_grid(free_boxes: list[tuple[float, float, float, float]], size_m: float) -> OccupancyGrid:
    """A map of axis-aligned free boxes (x0, y0, x1, y1 in metres), walled by 2 cells, unknown outside."""
    cells = int(round(size_m / RESOLUTION))
    inside = np.zeros((cells, cells), dtype=bool)
    for x0, y0, x1, y1 in free_boxes:
        rows = slice(int(round(y0 / RESOLUTION)), int(round(y1 / RESOLUTION)))
        cols = slice(int(round(x0 / RESOLUTION)), int(round(x1 / RESOLUTION)))
        inside[rows, cols] = True
    walls = ndimage.binary_dilation(inside, structure=np.ones((3, 3), dtype=bool), iterations=2) & ~inside
    data = np.full((cells, cells), UNKNOWN, dtype=np.int8)
    data[walls] = OCCUPIED
    data[inside] = 0
    return OccupancyGrid(data, RESOLUTION)


# ---- synthetic maps: exact expectations ------------------------------------------
def test_square_room_gets_one_goal_in_its_centre_looking_at_walls():
    grid = rooms_grid([(1.0, 1.0, 4.0, 4.0)], 5.0)  # 3 x 3 m: the centre sees every corner (2.12 m)
    plan = plan_exploration(grid, (1.5, 1.5), CONFIG)
    assert len(plan.corners) == 4
    assert len(plan.goals) == 1 and len(plan.added) == 0
    goal = plan.goals[0]
    assert math.hypot(goal.x - 2.5, goal.y - 2.5) <= RESOLUTION
    assert coverage(grid, plan.goals, start_xy=(1.5, 1.5)) == 1.0
    rows, _ = camera_hits(grid, goal.x, goal.y, goal.yaw, surface_mask(grid))
    assert len(rows) > 30


def test_large_square_room_adds_goals_for_the_corners_out_of_range():
    grid = rooms_grid([(1.0, 1.0, 5.0, 5.0)], 6.0)  # 4 x 4 m: corners 2.83 m from the centre
    plan = plan_exploration(grid, (1.5, 1.5), CONFIG)
    assert plan.clustered.shape == (1, 2)
    assert np.allclose(plan.clustered[0], (3.0, 3.0), atol=RESOLUTION)
    assert len(plan.added) >= 1
    assert coverage(grid, [plan.clustered[0]], start_xy=(1.5, 1.5)) < CONFIG.coverage_target
    assert coverage(grid, plan.goals, start_xy=(1.5, 1.5)) >= CONFIG.coverage_target


def test_l_corridor_gets_one_goal_per_arm_on_its_centre_line_in_driving_order():
    grid = rooms_grid([(1.0, 1.0, 5.0, 2.0), (4.0, 1.0, 5.0, 5.0)], 6.0)  # 1 m wide, arms 4 m long
    start = (1.4, 1.5)
    plan = plan_exploration(grid, start, replace(CONFIG, max_wall_goals=0))  # the shape's goals alone
    assert len(plan.corners) == 6
    assert len(plan.goals) == 2
    first, second = plan.goals
    assert abs(first.y - 1.5) <= RESOLUTION and 1.5 < first.x < 4.0  # horizontal arm, visited first
    assert abs(second.x - 4.5) <= RESOLUTION and 2.0 < second.y < 5.0  # vertical arm
    assert coverage(grid, plan.goals, start_xy=start) == 1.0


def test_a_wall_is_detectable_from_in_front_between_the_blind_range_and_the_far_range():
    grid = rooms_grid([(1.0, 1.0, 5.0, 4.0)], 6.0)  # the wall at y = 1.0 faces +y
    fronts = wall_fronts(grid, grid.free_mask)
    seen = detectable_wall_fronts(grid, 3.0, 2.0, fronts, 0.6, 2.5, math.radians(50.0))
    rows, cols = np.nonzero(seen & (np.indices(seen.shape)[0] == grid.world_to_cell(3.0, 1.02)[0]))
    xs, _ = grid.cell_to_world(rows, cols)
    xs = xs[(xs > 1.2) & (xs < 4.8)]  # not the corners' cells, which front the side walls too
    assert xs.min() == pytest.approx(3.0 - math.tan(math.radians(50.0)), abs=0.1)  # 50 deg off the normal
    assert xs.max() == pytest.approx(3.0 + math.tan(math.radians(50.0)), abs=0.1)
    assert not detectable_wall_fronts(grid, 3.0, 1.45, fronts, 0.6, 2.5, math.radians(50.0))[
        grid.world_to_cell(3.0, 1.02)
    ]  # 0.45 m in front: inside the Kinect's blind range
    assert not seen[grid.world_to_cell(1.02, 3.9)]  # the left wall's far end: 62 deg off its normal


def test_a_face_in_a_pocket_beside_a_wall_stub_gets_a_goal_that_can_detect_it():
    """gen_1004's Gargamel: a face on a stub's side, 0.95 m across from a wall. The shape and floor
    goals see the pocket only from 0.4 m (blind) or askew (66 deg), so the search never found him;
    a goal added for detection faces the stub from 0.6-1.0 m."""
    grid = rooms_grid([(1.0, 1.0, 6.0, 4.0)], 7.0)
    data = grid.data.copy()
    stub_col = grid.world_to_cell(2.0, 1.5)[1]
    rows = slice(grid.world_to_cell(2.0, 1.0)[0], grid.world_to_cell(2.0, 2.2)[0])
    data[rows, stub_col] = OCCUPIED  # a 5 cm stub 1 m out from the x = 1 wall, 1.2 m long
    grid = OccupancyGrid(data, RESOLUTION)
    face_front = (1.95, 1.6)  # the stub's side facing -x, where the face hangs

    def detects_face(goals) -> bool:
        fronts = wall_fronts(grid, grid.free_mask)
        for goal in goals:
            seen = detectable_wall_fronts(grid, goal.x, goal.y, fronts, 0.6, 2.5, math.radians(50.0))
            if seen[grid.world_to_cell(*face_front)]:
                return True
        return False

    without = plan_exploration(grid, (4.0, 2.5), replace(CONFIG, max_wall_goals=0))
    plan = plan_exploration(grid, (4.0, 2.5), CONFIG)
    assert not detects_face(without.goals)
    assert detects_face(plan.goals) and len(plan.wall_added) >= 1
    assert wall_detection_coverage(grid, plan.goals, (4.0, 2.5)) > wall_detection_coverage(
        grid, without.goals, (4.0, 2.5)
    )


def test_a_goal_needs_to_turn_only_towards_the_walls_it_detects_best():
    """Two goals in a 6 x 2 m room: each owns its end of the room, so neither need look down the
    room towards the other's end (its arc leaves out that bearing), and neither needs a full turn."""
    grid = rooms_grid([(1.0, 1.0, 7.0, 3.0)], 8.0)
    (left_first, left_turn), (right_first, right_turn) = look_arcs(
        grid, [(2.0, 2.0), (6.0, 2.0)], (2.0, 2.0), CONFIG
    )

    def covers(first: float, turn: float, bearing: float) -> bool:
        return (bearing - first) % (2.0 * math.pi) <= turn + CONFIG.camera_fov

    assert not covers(left_first, left_turn, 0.0) and covers(left_first, left_turn, math.pi)
    assert not covers(right_first, right_turn, math.pi) and covers(right_first, right_turn, 0.0)
    assert max(left_turn, right_turn) < 2.0 * math.pi - CONFIG.camera_fov - math.radians(30.0)


def test_visibility_stops_at_walls_and_range():
    grid = rooms_grid([(1.0, 1.0, 7.0, 7.0)], 8.0)
    seen = visible_cells(grid, 4.0, 4.0, 2.5)
    rows, cols = np.indices(grid.data.shape)
    xs, ys = grid.cell_to_world(rows, cols)
    distance = np.hypot(xs - 4.0, ys - 4.0)
    assert seen[grid.free_mask & (distance <= 2.5 - RESOLUTION)].all()
    assert not seen[distance > 2.5 + RESOLUTION].any()
    divided = rooms_grid([(1.0, 1.0, 3.0, 4.0), (3.1, 1.0, 5.0, 4.0)], 6.0)  # a 0.1 m wall between
    seen = visible_cells(divided, 2.0, 2.5, 2.5)
    assert not divided.is_free(3.05, 2.5)
    assert seen[divided.world_to_cell(2.9, 2.5)] and not seen[divided.world_to_cell(3.2, 2.5)]


def test_config_yaml_documents_exactly_the_defaults():
    params = yaml.safe_load(CONFIG_YAML.read_text())
    assert unknown_keys(params, ExplorationConfig) == []
    assert load_config(ExplorationConfig, params) == ExplorationConfig()
    assert set(params) == set(ExplorationConfig.__dataclass_fields__)


# ---- default and generated maps ----------------------------------------------------
@pytest.fixture(scope="module")
def maps(tmp_path_factory):
    """(name, grid, start, plan) for the default world and 20 generated ones."""
    folder = tmp_path_factory.mktemp("exploration_worlds")
    worlds = [("default", load_world("default"))]
    for seed in GENERATED_SEEDS:
        path = folder / f"gen_{seed}.yaml"
        worlds.append((f"gen_{seed}", parse_world(generate_world_data(seed, path), path)))
    result = []
    for name, world in worlds:
        grid = world_occupancy(world)
        start = (world.robot.x, world.robot.y)
        result.append((name, grid, start, plan_exploration(grid, start, CONFIG)))
    return result


def test_goals_have_room_and_the_planner_reaches_each_without_moving_it(maps):
    planner_params = yaml.safe_load(PLANNER_YAML.read_text())
    for name, grid, start, plan in maps:
        assert len(plan.goals) >= 5, name
        costmap = Costmap(grid, load_config(CostmapConfig, planner_params))
        planner = GlobalPlanner(load_config(PlannerConfig, planner_params))
        region = reachable_region(grid, start, CONFIG.passage_clearance)
        for goal in plan.goals:
            room = CONFIG.wall_goal_clearance if _added_for_detection(plan, goal) else CONFIG.goal_clearance
            assert grid.clearance(goal.x, goal.y) >= room - 1e-9, (name, goal)
            assert region[grid.world_to_cell(goal.x, goal.y)], (name, goal)
            assert planner.plan(costmap, start, (goal.x, goal.y)).snapped_by == 0.0, (name, goal)


def test_goals_see_the_whole_floor(maps):
    for name, grid, start, plan in maps:
        assert coverage(grid, plan.goals, 2.5, start) >= 0.98, name


def _added_for_detection(plan, goal) -> bool:
    return any(math.hypot(goal.x - x, goal.y - y) < 1e-9 for x, y in plan.wall_added)


def test_goals_keep_the_minimum_distance(maps):
    """Goals from the map's shape and for floor coverage keep min_goal_distance apart; a goal added
    for detection keeps wall_goal_min_distance from every goal."""
    for name, _, _, plan in maps:
        points = np.array([(g.x, g.y) for g in plan.goals])
        gaps = np.hypot(*(points[:, None, :] - points[None, :, :]).transpose(2, 0, 1))
        np.fill_diagonal(gaps, np.inf)
        for_detection = np.array([_added_for_detection(plan, g) for g in plan.goals])
        if (~for_detection).sum() > 1:
            assert gaps[np.ix_(~for_detection, ~for_detection)].min() >= CONFIG.min_goal_distance - 1e-9, name
        if for_detection.any():
            assert gaps[for_detection].min() >= CONFIG.wall_goal_min_distance - 1e-9, name


def test_a_tour_from_where_the_robot_stands_goes_by_path_not_by_straight_line():
    """A U of two 1 m corridors joined at the far end: the goal just across the wall from the
    robot is the last one by path, so a tour from the end of one arm goes down it and back."""
    grid = rooms_grid([(1.0, 1.0, 5.0, 2.0), (1.0, 3.0, 5.0, 4.0), (4.0, 1.0, 5.0, 4.0)], 6.0)
    goals = np.array([(1.5, 3.5), (4.5, 2.5), (3.0, 1.5), (3.0, 3.5)])
    order = tour_from(grid, (1.5, 1.5), goals, CONFIG)
    assert order == [2, 1, 3, 0]  # (1.5, 3.5) lies 2 m away in a straight line, 8 m by path
    assert tour_from(grid, (1.5, 3.5), goals[1:], CONFIG) == [2, 0, 1]
    assert tour_from(grid, (1.5, 1.5), goals[:1], CONFIG) == [0]


def test_tour_is_shorter_than_random_orders(maps):
    rng = np.random.default_rng(5)
    for name, _, _, plan in maps:
        lengths = plan.path_lengths
        ours = tour_length(lengths, list(range(1, len(lengths))))
        assert ours == pytest.approx(plan.tour_length)
        shuffled = [
            tour_length(lengths, list(rng.permutation(np.arange(1, len(lengths))))) for _ in range(20)
        ]
        assert ours < 0.8 * min(shuffled), (name, ours, min(shuffled))


def test_path_lengths_follow_the_free_space(maps):
    name, grid, start, plan = maps[0]
    nodes = np.vstack([start, [(g.x, g.y) for g in plan.goals]])
    lengths = geodesics(grid, reachable_region(grid, start, CONFIG.passage_clearance), nodes).lengths
    assert np.allclose(lengths, plan.path_lengths)
    straight = np.hypot(*(nodes[:, None, :] - nodes[None, :, :]).transpose(2, 0, 1))
    assert (lengths >= straight - RESOLUTION).all()
    assert (lengths > straight + 0.5).any()  # some goals lie in other rooms, round a wall


def test_each_goal_looks_at_walls_over_its_look_around_and_few_turn_a_full_circle(maps):
    """A goal's heading and its planned turn left (exploration.look_arcs) bring walls into view;
    the turns together are well short of a full turn at every goal."""
    for name, grid, _, plan in maps:
        walls = surface_mask(grid)
        for goal in plan.goals:
            yaws = goal.yaw + np.linspace(0.0, goal.turn, max(2, int(goal.turn / 0.2) + 1))
            seen = sum(len(camera_hits(grid, goal.x, goal.y, yaw, walls)[0]) for yaw in yaws)
            assert seen >= CONFIG.min_new_wall_cells, (name, goal)
        assert sum(goal.turn for goal in plan.goals) < 0.8 * 2.0 * math.pi * len(plan.goals), name


def test_baseline_is_a_reachable_lattice_visited_nearest_first(maps):
    name, grid, start, _ = maps[0]
    goals = grid_baseline_goals(grid, start, 1.0, CONFIG.goal_clearance)
    assert 15 <= len(goals) <= 30, len(goals)
    region = reachable_region(grid, start, CONFIG.passage_clearance)
    here, left = start, [(g.x, g.y) for g in goals]
    for goal in goals:
        assert grid.clearance(goal.x, goal.y) >= CONFIG.goal_clearance - 1e-9
        assert region[grid.world_to_cell(goal.x, goal.y)]
        assert (goal.x, goal.y) == min(left, key=lambda p: math.hypot(p[0] - here[0], p[1] - here[1]))
        left.remove((goal.x, goal.y))
        here = (goal.x, goal.y)
    offsets = np.array([(g.x - goals[0].x, g.y - goals[0].y) for g in goals])
    assert np.allclose(offsets, np.round(offsets), atol=1e-9)  # on a 1 m lattice
    assert coverage(grid, goals, 2.5, start) > 0.9
