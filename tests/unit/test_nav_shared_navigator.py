"""The planner node's locked Navigator and one goal's loop state (navigation.shared_navigator)."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from erazem_geometry.grid import OccupancyGrid
from navigation.costmap import CostmapConfig
from navigation.global_planner import GlobalPlanner, PlannerConfig
from navigation.local_controller import ControllerConfig, LocalController
from navigation.navigator import ABORTED, ACTIVE, SUCCEEDED, NavigatorConfig, Step
from navigation.recovery import RecoveryConfig
from navigation.shared_navigator import GoalSession, SharedNavigator, goal_ending

RES = 0.05


def room(size_m=4.0) -> OccupancyGrid:
    cells = int(size_m / RES)
    data = np.zeros((cells, cells), dtype=np.int8)
    data[:2, :] = data[-2:, :] = data[:, :2] = data[:, -2:] = 100
    return OccupancyGrid(data, RES)


def shared() -> SharedNavigator:
    return SharedNavigator(
        NavigatorConfig(),
        CostmapConfig(),
        GlobalPlanner(PlannerConfig()),
        LocalController(ControllerConfig()),
        RecoveryConfig(),
    )


def test_the_first_map_makes_the_navigator_and_a_later_one_replaces_its_costmap():
    nav = shared()
    assert not nav.ready
    first = nav.set_map(room())
    assert nav.ready and nav.navigator.costmap is first
    navigator = nav.navigator
    second = nav.set_map(room(3.0))
    assert nav.navigator is navigator and navigator.costmap is second
    assert nav.occupancy_values().shape == (60, 60)


def test_a_goal_is_planned_stepped_and_its_plan_handed_out_once():
    nav = shared()
    nav.set_map(room())
    step = nav.set_goal((3.0, 2.0, 0.0), (1.0, 2.0, 0.0), 0.0)
    assert step.status == ACTIVE
    step, notes = nav.step((1.0, 2.0, 0.0), 0.1)
    assert step.status == ACTIVE and step.linear >= 0.0 and isinstance(notes, list)
    plan = nav.new_plan()
    assert plan is not None and math.hypot(*np.subtract(plan.path[-1], (3.0, 2.0))) < 0.1
    assert nav.new_plan() is None, "the same plan is not handed out twice"
    nav.cancel()


def test_a_goal_inside_a_wall_is_aborted_at_once():
    nav = shared()
    nav.set_map(room())
    assert nav.set_goal((0.02, 2.0, 0.0), (1.0, 2.0, 0.0), 0.0).status == ABORTED


def test_a_scan_in_the_map_marks_the_live_layer():
    nav = shared()
    nav.set_map(room())
    before = nav.occupancy_values().copy()
    sensor = np.eye(4)
    sensor[:2, 3] = (1.0, 2.0)
    scan = SimpleNamespace(
        ranges=[1.0] * 5, angle_min=-0.1, angle_increment=0.05, range_min=0.1, range_max=5.0
    )
    nav.add_scan(sensor, scan, 1)
    assert (nav.occupancy_values() > before).any(), "an obstacle 1 m ahead is marked"


def test_the_goal_session_logs_each_note_once_and_times_the_missing_pose():
    session = GoalSession(pose_timeout_s=2.0, now=10.0)
    assert session.new_notes(["a"]) == ["a"]
    assert session.new_notes(["a", "b"]) == ["b"] and session.new_notes(["a", "b"]) == []
    session.restart()
    assert session.new_notes(["c"]) == ["c"]
    assert not session.pose_lost(12.0) and session.pose_lost(12.5)
    session.pose_seen(12.4)
    assert not session.pose_lost(14.0)


@pytest.mark.parametrize(
    ("step", "ending"),
    [
        (Step(0.0, 0.0, SUCCEEDED, "goal reached"), ("succeeded", "goal reached", "goal reached")),
        (Step(0.0, 0.0, ABORTED, "no path"), ("aborted", "no path", "goal aborted: no path")),
        (Step(0.1, 0.0, ACTIVE), None),
    ],
)
def test_a_step_ends_the_goal_as_move_base_would(step, ending):
    assert goal_ending(step) == ending
