"""The movement controller node's decisions (movement.controller_support) and its goal book
(erazem_ros.actions.GoalHandles), without ROS: real TaskQueue, fake runner and goal handles."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.messages import pose_from_xyz_yaw
from erazem_ros.actions import GoalHandles
from movement import controller_support as support
from movement.exploration import ExplorationConfig
from movement.task_queue import Outcome, TaskQueue


def test_a_cylinder_in_another_frame_or_at_nan_is_no_well():
    state = support.RobotState("map")
    assert state.add_well("c1", "odom", 1.0, 2.0) == "in frame odom"
    assert state.add_well("c2", "map", math.nan, 2.0) == "at non-finite (nan, 2.0)"
    assert state.add_well("c3", "", 1.0, 2.0) == "" and state.add_well("c4", "map", 3.0, 4.0) == ""
    assert state.add_well("c3", "map", 1.5, 2.0) == ""  # the same well, seen again: its newer position
    assert state.wells() == [(1.5, 2.0), (3.0, 4.0)]


def test_the_arm_check_waits_for_every_joint_and_remembers_the_worst_error():
    state = support.RobotState("map")
    at_pose = state.arm_check(("a", "b"), (0.0, 1.0), 0.05)
    assert not at_pose() and state.arm_error_rad == math.inf, "no joint states yet"
    state.set_joints(["a", "b"], [0.02, 0.8])
    assert not at_pose() and state.arm_error_rad == pytest.approx(0.2)
    state.set_joints(["a"], [0.0])  # a torn message keeps the last error
    assert not at_pose() and state.arm_error_rad == pytest.approx(0.2)
    state.set_joints(["a", "b"], [0.01, 0.97])
    assert at_pose() and state.arm_error_rad == pytest.approx(0.03)
    assert state.arm_check(("a",), (5.0,), 0.05) and state.arm_error_rad == math.inf, (
        "a new check starts afresh"
    )
    assert (
        support.arm_missed(10.0, 0.2)
        == "/joint_states not at the pose within 10 s (worst joint 0.200 rad off)"
    )


def test_the_hook_and_the_grid_are_kept_as_heard():
    state = support.RobotState("map")
    assert state.hook_loaded() is None and state.grid() is None
    state.set_hook_loaded(1)
    assert state.hook_loaded() is True


def goal(kind, frame="map", placement="", pose=(1.0, 2.0, 0.5)):
    target = SimpleNamespace(
        header=SimpleNamespace(frame_id=frame), pose=pose_from_xyz_yaw(*pose[:2], 0.0, pose[2])
    )
    return SimpleNamespace(kind=kind, placement=placement, target=target)


def test_a_targeted_goal_carries_its_pose_and_goes_to_the_end_by_default():
    payload, placement, reason = support.goal_request(goal("approach"), "map")
    assert reason is None and placement == "end"
    assert payload == pytest.approx((1.0, 2.0, 0.5))
    assert support.goal_request(goal("wander", frame=""), "map")[0] is None


def test_a_goal_in_another_frame_or_of_an_unknown_kind_is_rejected_with_the_reason():
    assert support.goal_request(goal("approach", frame="odom"), "map")[2] is not None
    assert support.goal_request(goal("dance"), "map")[2] is not None


@pytest.mark.parametrize(
    ("outcome", "closing"),
    [
        (Outcome(True), "succeeded"),
        (Outcome(False, "blocked"), "aborted"),
        (Outcome(False, cancelled=True), "canceled"),
    ],
)
def test_an_outcome_closes_its_goal_as_actionlib_names_it(outcome, closing):
    assert support.goal_closing(outcome) == closing


def test_a_respawned_tour_resumes_once_and_the_next_map_plans_afresh():
    saved = {"goals": [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], "done": [0], "passes": 0, "run_id": "r1"}
    tour = support.Tour([], saved, "r1", ExplorationConfig())
    assert tour.resumed and tour.plan.goals == [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0)]
    assert "1 of 2 goals done, pass 1" in support.resumed_tour_note(tour.plan)
    assert not tour.plans_for_new_map(), "the resumed tour is the first map's"
    assert tour.plans_for_new_map()
    other_launch = support.Tour([], saved, "r2", ExplorationConfig())
    assert not other_launch.resumed and other_launch.plans_for_new_map()


def test_fixed_goals_are_never_replanned():
    tour = support.Tour([[1, 2, 0]], None, "r1", ExplorationConfig())
    assert tour.plan.goals == [(1, 2, 0)] and not tour.plans_for_new_map()


def test_a_tour_starts_at_the_robot_or_at_the_maps_centre():
    data = np.zeros((40, 60), dtype=np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    grid = OccupancyGrid(data, 0.05)
    assert support.tour_start(grid, (0.4, 0.5, 1.0)) == (0.4, 0.5)
    assert support.tour_start(grid, None) == pytest.approx(tuple(grid.cell_to_world(20, 30)))
    tour = support.Tour([], None, "r", ExplorationConfig())
    count = tour.plan_from(grid, None)
    assert count >= 1 and len(tour.plan.goals) == count


class Handle:
    def __init__(self, goal_id: str, status: int = 0):
        self.goal_id, self.status, self.calls = goal_id, status, []

    def get_goal_id(self):
        return SimpleNamespace(id=self.goal_id)

    def get_goal_status(self):
        return SimpleNamespace(status=self.status)

    def __getattr__(self, name):
        if name.startswith(("set_", "publish_")):
            return lambda *args: self.calls.append((name, *args))
        raise AttributeError(name)


def test_goal_handles_follow_a_task_from_its_goal_to_its_result():
    handles, queue = GoalHandles(), TaskQueue(lambda task, outcome: None)
    first, second = Handle("g1"), Handle("g2", status=2)
    task = handles.file(first, lambda: queue.add("wander"))
    other = handles.file(second, lambda: queue.add("wander"))
    assert handles.task_ids_of("g2") == [other.task_id] and handles.task_ids_of("nope") == []
    handles.accept(task.task_id, "running wander")
    handles.accept(other.task_id, "running wander")  # no longer pending (cancelled meanwhile): left alone
    handles.feedback(task.task_id, "fb")
    handles.close(task.task_id, "succeeded", "result", "done")
    handles.close(task.task_id, "aborted", "result", "twice")  # forgotten after its result
    assert first.calls == [
        ("set_accepted", "running wander"),
        ("publish_feedback", "fb"),
        ("set_succeeded", "result", "done"),
    ]
    assert second.calls == []


class Runner:
    def __init__(self, outcomes):
        self.outcomes = list(outcomes)

    def run(self, task, stop_reason, report):
        report("going", 1)
        outcome = self.outcomes.pop(0)
        if isinstance(outcome, Exception):
            raise outcome
        return outcome


def worker_with(outcomes):
    done, reports, errors, markers = [], [], [], []
    queue = TaskQueue(lambda task, outcome: done.append((task.task_id, outcome.success, outcome.reason)))
    handles = GoalHandles()
    worker = support.TaskWorker(
        queue,
        Runner(outcomes),
        handles,
        lambda task, status, retries: reports.append((task.task_id, status, retries)),
        errors.append,
        lambda: markers.append(True),
    )
    return worker, queue, done, reports, errors, markers


def test_the_worker_runs_a_task_and_files_its_outcome():
    worker, queue, done, reports, errors, markers = worker_with([Outcome(True, "there")])
    task = queue.add("approach", (1.0, 2.0, 0.0))
    worker.run_next(0.0)
    assert done == [(task.task_id, True, "there")] and reports == [(task.task_id, "going", 1)]
    assert errors == [] and markers == []
    worker.run_next(0.0)  # nothing queued: nothing happens
    assert len(done) == 1


def test_a_task_that_raises_fails_with_its_error_and_the_worker_goes_on():
    worker, queue, done, reports, errors, markers = worker_with([RuntimeError("boom"), Outcome(True)])
    failed, fine = queue.add("wander"), queue.add("wander")
    worker.run_next(0.0)
    worker.run_next(0.0)
    assert errors == [f"wander #{failed.task_id} raised RuntimeError('boom')"]
    assert done == [(failed.task_id, False, "internal error: RuntimeError('boom')"), (fine.task_id, True, "")]
    assert markers == [True, True], "the tour markers are published after every wander"


def test_a_task_moved_to_the_end_is_reported_so():
    worker, queue, done, reports, errors, _ = worker_with([Outcome(False, "blocked", move_to_end=True)])
    task = queue.add("approach", (1.0, 2.0, 0.0))
    worker.run_next(0.0)
    assert done == [] and reports[-1] == (task.task_id, "moved to the end of the queue: blocked", 0)


def test_a_new_map_marks_its_tour_as_being_planned_until_planning_ends_however_it_ends():
    data = np.zeros((40, 60), dtype=np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    tour = support.Tour([], None, "r", ExplorationConfig())
    assert not tour.plan.planning
    assert tour.plans_for_new_map() and tour.plan.planning
    tour.plan_from(OccupancyGrid(data, 0.05), None)
    assert not tour.plan.planning and tour.plan.goals
    assert tour.plans_for_new_map() and tour.plan.planning
    with pytest.raises(ValueError):
        tour.plan_from(OccupancyGrid(np.full((40, 60), 100, dtype=np.int8), 0.05), None)
    assert not tour.plan.planning, "a map with no goals must not leave wanders waiting"
