"""KillNode waits `after_s` sim seconds past the brain's first entry into its state, then kills once."""

import threading

import fault_drivers
from fault_drivers import KillNode


class Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def get_time(self) -> float:
        return self.now


class FakeWatch:
    """A Watch without ROS: the states it was told of, at the fake clock's times."""

    first_entered = fault_drivers.Watch.first_entered

    def __init__(self) -> None:
        self.rospy, self.lock, self.entered = Clock(), threading.Lock(), {}
        self.state = ""

    def enter(self, state: str) -> None:
        self.entered.setdefault(state, self.rospy.now)
        self.state = state


def test_the_node_is_killed_after_s_into_the_state_and_only_once(monkeypatch):
    kills = []
    monkeypatch.setattr(fault_drivers, "node_pid", lambda node: 4242)
    monkeypatch.setattr(fault_drivers.os, "kill", lambda pid, sig: kills.append(pid))
    watch, driver = FakeWatch(), KillNode("/brain", ("FINDING_WOMAN",), after_s=0.3)
    watch.rospy.now = 10.0
    driver.poll(watch)  # the state not entered yet
    watch.enter("FINDING_WOMAN")
    watch.rospy.now = 10.2
    driver.poll(watch)
    assert kills == [] and not driver.done
    watch.enter("APPROACHING_WOMAN")  # moving on does not reset the first entry
    watch.rospy.now = 10.31
    driver.poll(watch)
    watch.rospy.now = 11.0
    driver.poll(watch)
    assert kills == [4242]
    assert driver.done == {"killed": "/brain", "pid": 4242, "in": "APPROACHING_WOMAN", "sim_s": 10.31}


def test_a_move_waits_until_the_brain_has_noticed_the_last_one():
    """mission_world_changes: the ring trusted in its corner while the brain still approached the
    empty pedestal must not be moved on before the brain has been back to FINDING_RING."""

    class Timeline:
        seen = fault_drivers.Watch.seen
        seen_in_turn = fault_drivers.Watch.seen_in_turn

        def __init__(self, timeline):
            self.lock, self.timeline, self.entered = threading.Lock(), timeline, {}

    racing = Timeline([(5.0, "FINDING_RING"), (6.0, "APPROACHING_RING")])
    assert racing.seen(("APPROACHING_RING",), since=5.5)
    assert not racing.seen_in_turn(("FINDING_RING",), ("APPROACHING_RING",), since=5.5), (
        "noticed before the move"
    )
    noticed = Timeline(
        [(5.0, "FINDING_RING"), (6.0, "APPROACHING_RING"), (9.0, "FINDING_RING"), (9.1, "APPROACHING_RING")]
    )
    assert noticed.seen_in_turn(("FINDING_RING",), ("APPROACHING_RING",), since=5.5)
    assert not Timeline([(9.0, "FINDING_RING")]).seen_in_turn(
        ("FINDING_RING",), ("APPROACHING_RING",), since=5.5
    )
