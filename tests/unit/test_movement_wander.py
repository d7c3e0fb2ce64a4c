"""The wander plan: goals left in a pass, and the record a respawned movement controller resumes from."""

import math

from movement.wander import WanderPlan

GOALS = [(0.0, 0.0, 0.0), (1.0, 0.5, 1.57), (2.0, -1.0, 3.14)]


def test_a_pass_goes_on_with_the_goals_left_and_a_finished_pass_starts_over():
    plan = WanderPlan(GOALS)
    plan.mark_done(0)
    assert [index for index, _ in plan.remaining()] == [1, 2]
    plan.finish_pass()
    assert [index for index, _ in plan.remaining()] == [0, 1, 2]
    assert plan.passes == 1


def test_every_change_is_announced_and_the_record_resumes_the_same_plan():
    saved = []
    plan = WanderPlan(on_change=lambda p: saved.append(p.record("run-1")))
    plan.set_goals(GOALS)
    plan.mark_done(1)
    plan.finish_pass()
    list(plan.remaining())  # the finished pass starts the next one
    plan.mark_done(2)
    assert [record["done"] for record in saved] == [[], [], [1], [0, 1, 2], [], [2]]
    assert saved[-1]["passes"] == 1
    respawned = WanderPlan()
    assert respawned.resume(saved[-1], "run-1")
    assert respawned.goals == GOALS and respawned.done == {2} and respawned.passes == 1
    assert [index for index, _ in respawned.remaining()] == [0, 1]


def test_a_planned_tour_with_look_arounds_resumes_with_them():
    goals = [(1.0, 2.0, 0.5, 1.25), (3.0, 1.0, -1.0, 0.0)]  # (x, y, yaw, turn), as exploration plans them
    respawned = WanderPlan()
    assert respawned.resume(WanderPlan(goals).record("run-1"), "run-1")
    assert respawned.goals == goals


def test_resume_ignores_another_launch_and_torn_records_without_changing_the_plan():
    good = WanderPlan(GOALS)
    good.mark_done(0)
    record = good.record("run-1")
    torn = [
        None,
        "goals",
        dict(record, run_id="run-0"),
        {key: value for key, value in record.items() if key != "done"},
        dict(record, goals=[]),
        dict(record, goals=[[0.0, 0.0]]),
        dict(record, goals=[[0.0, 0.0, 0.0, 1.0, 2.0]]),
        dict(record, goals=[[0.0, math.nan, 0.0]]),
        dict(record, goals=[["a", 0.0, 0.0]]),
        dict(record, done=[3]),
        dict(record, done=[-1]),
        dict(record, done=None),
        dict(record, passes=-1),
    ]
    for bad in torn:
        plan = WanderPlan([(5.0, 5.0, 0.0)])
        announced = []
        plan.on_change = announced.append
        assert not plan.resume(bad, "run-1"), bad
        assert plan.goals == [(5.0, 5.0, 0.0)] and plan.done == set() and plan.passes == 0
        assert announced == []
