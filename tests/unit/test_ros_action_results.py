"""A goal that finished before SimpleActionClient stored its handle still counts as finished,
and its dropped transitions are not logged as an ERROR."""

from dataclasses import dataclass

import actionlib
import pytest
from actionlib import CommState

from erazem_ros.actions import SimpleActionClient, goal_done, wait_for_goal


@dataclass
class Handle:
    state: int

    def get_comm_state(self) -> int:
        return self.state


@dataclass
class Client:
    """A SimpleActionClient after the race: its own done condition may never be signalled."""

    gh: Handle | None
    signalled: bool = False

    def wait_for_result(self, timeout) -> bool:
        return self.signalled


@pytest.mark.parametrize(
    ("client", "done"),
    [
        (Client(Handle(CommState.DONE)), True),  # transitions dropped as "not tracking": done anyway
        (Client(Handle(CommState.ACTIVE)), False),
        (Client(Handle(CommState.WAITING_FOR_RESULT)), False),  # status says SUCCEEDED, no result yet
        (Client(None), False),  # no goal sent
        (Client(Handle(CommState.ACTIVE), signalled=True), True),  # the normal case
    ],
)
def test_a_goal_is_done_when_its_handle_has_its_result(client, done):
    assert wait_for_goal(client, 0.0) is done
    assert goal_done(client) is (client.gh is not None and client.gh.state == CommState.DONE)


def test_transitions_of_an_untracked_handle_are_dropped_without_an_error(monkeypatch):
    handled, errors = [], []
    monkeypatch.setattr(
        actionlib.SimpleActionClient, "_handle_transition", lambda self, gh: handled.append(gh)
    )
    monkeypatch.setattr("rospy.logerr", errors.append)
    client = SimpleActionClient.__new__(SimpleActionClient)  # no ROS master: the handler alone
    tracked, old = Handle(CommState.ACTIVE), Handle(CommState.DONE)
    client.gh = None  # send_goal has forgotten the old handle and not yet stored the new one
    client._handle_transition(tracked)
    client.gh = tracked
    client._handle_transition(old)  # a late transition of the goal it replaced
    client._handle_transition(tracked)
    assert handled == [tracked] and errors == []
