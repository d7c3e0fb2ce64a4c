"""actionlib help for the nodes that are action clients (brain -> /movement, movement -> /move_base).

`SimpleActionClient.send_goal` forgets the old goal handle, publishes the goal
and only then stores the new handle. A server that finishes within a few
milliseconds (an approach to where the robot already stands) delivers its
transitions in between: the client logs "Got a transition callback on a goal
handle that we're not tracking", drops them, and `wait_for_result` never
returns, so the caller waits out its whole time-out. The handle's own state
machine did follow the server to DONE, so asking it directly is reliable.
`SimpleActionClient` here drops those transitions without the ERROR, which
read like a fault to anyone watching /rosout (it was logged in 72 of 103 fault
missions, by the brain and the movement controller).
"""

from __future__ import annotations

import actionlib
from actionlib import CommState


class SimpleActionClient(actionlib.SimpleActionClient):
    """actionlib's SimpleActionClient without the false ERROR of its send_goal race.

    Transitions of a handle it does not (yet, or any more) track are dropped as
    actionlib drops them, silently; `wait_for_goal` reads the handle's own state, so
    nothing waits on them.
    """

    def _handle_transition(self, gh) -> None:
        if gh != self.gh:
            return
        super()._handle_transition(gh)


def goal_done(client) -> bool:
    """Whether the current goal of a `SimpleActionClient` has its result, missed transitions or not."""
    handle = client.gh
    return handle is not None and handle.get_comm_state() == CommState.DONE


def wait_for_goal(client, timeout) -> bool:
    """`client.wait_for_result(timeout)` that also returns True for a goal finished too fast to be
    tracked (module docstring); `timeout` is a rospy.Duration."""
    return client.wait_for_result(timeout) or goal_done(client)
