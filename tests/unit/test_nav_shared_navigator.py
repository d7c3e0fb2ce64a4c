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
from navigation.shared_navigator import (
    CANCELLED,
    CONFIGS,
    Ending,
    GoalSession,
    SharedNavigator,
    goal_ending,
    refused,
)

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
        (Step(0.0, 0.0, SUCCEEDED, "goal reached"), Ending("succeeded", "goal reached", "goal reached")),
        (Step(0.0, 0.0, ABORTED, "no path"), Ending("aborted", "no path", "goal aborted: no path")),
        (Step(0.1, 0.0, ACTIVE), None),
    ],
)
def test_a_step_ends_the_goal_as_move_base_would(step, ending):
    assert goal_ending(step) == ending


def test_from_configs_builds_the_navigator_of_the_node_parameter_sections():
    costmap, navigator = CostmapConfig(robot_radius=0.2, inflation_radius=0.3), NavigatorConfig()
    nav = SharedNavigator.from_configs(
        costmap, navigator, PlannerConfig(), ControllerConfig(), RecoveryConfig()
    )
    assert nav.costmap_config is costmap and nav.navigator_config is navigator
    assert isinstance(nav.planner, GlobalPlanner) and isinstance(nav.controller, LocalController)
    assert CONFIGS[1:] == (CostmapConfig, NavigatorConfig, PlannerConfig, ControllerConfig, RecoveryConfig)


def test_take_map_says_the_costmap_size_or_why_the_map_is_unusable(monkeypatch):
    nav = shared()
    assert nav.take_map(room()) == (True, "planner: costmap 80 x 80")
    assert nav.ready

    def unusable(grid, config):
        raise ValueError("map too small")

    monkeypatch.setattr("navigation.shared_navigator.Costmap", unusable)
    assert nav.take_map(room()) == (False, "planner: unusable /map: map too small")
    assert nav.navigator.costmap.grid.width == 80, "the old costmap stays"


def test_start_goal_gives_the_reason_only_for_a_refused_goal():
    nav = shared()
    nav.set_map(room())
    assert nav.start_goal((3.0, 2.0, 0.0), (1.0, 2.0, 0.0), 0.0) is None
    reason = nav.start_goal((0.02, 2.0, 0.0), (1.0, 2.0, 0.0), 1.0)
    assert isinstance(reason, str) and reason


def test_a_cycle_drives_hands_out_a_new_plan_once_and_marks_the_pose_seen():
    nav = shared()
    nav.set_map(room())
    nav.start_goal((3.0, 2.0, 0.0), (1.0, 2.0, 0.0), 0.0)
    session = GoalSession(pose_timeout_s=1.0, now=0.0)
    first = nav.cycle(session, (1.0, 2.0, 0.0), 5.0)
    assert first.ending is None and first.linear >= 0.0
    assert first.plan is not None and math.hypot(*np.subtract(first.plan.path[-1], (3.0, 2.0))) < 0.1
    assert not session.pose_lost(5.5), "the cycle's pose counts as seen at its time"
    second = nav.cycle(session, (1.0, 2.0, 0.0), 5.1)
    assert second.plan is None, "the same plan is not handed out twice"
    assert second.notes == [] or set(second.notes).isdisjoint(first.notes)


def test_a_cycle_at_the_goal_ends_it_as_succeeded():
    nav = shared()
    nav.set_map(room())
    nav.start_goal((2.0, 2.0, 0.0), (2.0, 2.0, 0.0), 0.0)
    session = GoalSession(pose_timeout_s=1.0, now=0.0)
    endings = [nav.cycle(session, (2.0, 2.0, 0.0), 0.1 * i).ending for i in range(1, 30)]
    ending = next(e for e in endings if e is not None)
    assert ending.outcome == "succeeded" and ending.stop and not ending.cancel and not ending.warns


def test_a_navigator_error_in_a_cycle_aborts_the_goal_and_cancels_it(monkeypatch):
    nav = shared()
    nav.set_map(room())
    nav.start_goal((3.0, 2.0, 0.0), (1.0, 2.0, 0.0), 0.0)

    def broken(pose, now):
        raise ValueError("pose is not finite")

    monkeypatch.setattr(nav.navigator, "step", broken)
    cycle = nav.cycle(GoalSession(1.0, 0.0), (1.0, 2.0, 0.0), 0.1)
    assert cycle.ending == Ending(
        "aborted",
        "internal error: pose is not finite",
        "goal aborted on an internal error: pose is not finite",
        cancel=True,
    )
    assert cycle.notes == [] and cycle.plan is None and (cycle.linear, cycle.angular) == (0.0, 0.0)


def test_a_missing_pose_aborts_the_goal_only_after_the_pose_timeout():
    session = GoalSession(pose_timeout_s=2.0, now=10.0)
    assert session.pose_missing(11.9, LookupError("no map -> base_footprint")) is None
    ending = session.pose_missing(12.1, LookupError("no map -> base_footprint"))
    assert ending == Ending("aborted", "lost the robot pose: no map -> base_footprint", cancel=True)
    assert ending.stop and ending.warns


def test_refusals_and_cancels_close_the_goal_as_move_base_does():
    assert refused("no map received yet", stop=False) == Ending(
        "aborted", "no map received yet", "goal refused: no map received yet", stop=False
    )
    assert refused("in a wall").stop, "a goal refused mid-way stops the base"
    assert CANCELLED.outcome == "preempted" and CANCELLED.text == "goal cancelled"
    assert CANCELLED.cancel and CANCELLED.stop and CANCELLED.log == ""
