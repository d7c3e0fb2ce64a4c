"""The movement controller's task queue: order, cancel, reorder, "now", moved to the end once."""

from movement.task_queue import PLACEMENT_NOW, Outcome, TaskQueue


def make_queue():
    done = []
    return TaskQueue(lambda task, outcome: done.append((task.label, outcome))), done


def test_tasks_run_one_by_one_in_order_and_report_once():
    queue, done = make_queue()
    for label in "abc":
        queue.add("approach", label=label)
    ran = []
    while (task := queue.start_next()) is not None:
        ran.append(task.label)
        queue.finish_current(Outcome(task.label != "b", "" if task.label != "b" else "blocked"))
    assert ran == ["a", "b", "c"]
    assert [(label, o.success, o.reason) for label, o in done] == [
        ("a", True, ""),
        ("b", False, "blocked"),
        ("c", True, ""),
    ]


def test_cancel_pending_removes_it_and_cancel_current_asks_it_to_stop():
    queue, done = make_queue()
    a = queue.add("wander", label="a")
    b = queue.add("approach", label="b")
    assert queue.start_next() is a
    assert queue.cancel(b.task_id)
    assert done[0][0] == "b" and done[0][1].cancelled
    assert queue.stop_reason() is None
    assert queue.cancel(a.task_id)
    assert queue.stop_reason() == "cancelled"
    queue.finish_current(Outcome(False, "stopped after 2 goals"))
    assert done[1][0] == "a" and done[1][1].cancelled and not done[1][1].success
    assert queue.start_next() is None
    assert not queue.cancel(12345)


def test_now_preempts_the_current_task_which_goes_back_right_after_it():
    queue, done = make_queue()
    wander = queue.add("wander", label="wander")
    queue.add("approach", label="later")
    assert queue.start_next() is wander
    urgent = queue.add("approach", label="urgent", placement=PLACEMENT_NOW)
    assert queue.stop_reason() == "preempted"
    queue.finish_current(Outcome(False, "preempted", preempted=True))
    assert done == []  # a pre-empted task has not ended
    assert [t["label"] for t in queue.snapshot()["pending"]] == ["urgent", "wander", "later"]
    assert queue.start_next() is urgent


def test_reorder_and_snapshot():
    queue, _ = make_queue()
    tasks = [queue.add("approach", label=label) for label in "abcd"]
    assert queue.move(tasks[3].task_id, 0)
    assert queue.move(tasks[0].task_id, 99)
    assert [t["label"] for t in queue.snapshot()["pending"]] == ["d", "b", "c", "a"]
    assert queue.snapshot()["current"] is None


def test_a_failing_approach_is_moved_to_the_end_once_then_reported_failed():
    queue, done = make_queue()
    first = queue.add("approach", label="far")
    queue.add("approach", label="near")
    assert queue.start_next() is first
    queue.finish_current(Outcome(False, "no path", move_to_end=True, retries=3))
    assert done == []
    assert [t["label"] for t in queue.snapshot()["pending"]] == ["near", "far"]
    assert queue.start_next().label == "near"
    queue.finish_current(Outcome(True))
    assert queue.start_next() is first
    queue.finish_current(Outcome(False, "no path", move_to_end=True, retries=3))
    label, outcome = done[-1]
    assert label == "far" and not outcome.success
    assert "moved to the end" in outcome.reason and "no path" in outcome.reason
    assert outcome.retries == 6


def test_bad_placement_is_refused():
    queue, _ = make_queue()
    try:
        queue.add("approach", placement="soon")
    except ValueError as error:
        assert "placement" in str(error)
    else:
        raise AssertionError("a bad placement must raise")
