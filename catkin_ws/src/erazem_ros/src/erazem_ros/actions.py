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

import threading

import actionlib
import rospy
from actionlib import CommState
from actionlib_msgs.msg import GoalStatus

STATE_NAMES = {value: name for name, value in vars(GoalStatus).items() if name.isupper()}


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


def run_goal(client, goal, timeout_s: float, should_stop, server_wait_s: float, name: str, on_cancel=None):
    """Send `goal` on `client` (a SimpleActionClient) and wait for it, cancelling it (and calling
    `on_cancel`) when `should_stop()` gives a reason, after `timeout_s` or at shutdown: (succeeded, why)."""
    if not client.wait_for_server(rospy.Duration(server_wait_s)):
        return False, f"no /{name} action server within {server_wait_s:.0f} s"
    client.send_goal(goal)
    deadline = rospy.get_time() + timeout_s
    while not wait_for_goal(client, rospy.Duration(0.05)):
        if should_stop() is not None or rospy.get_time() > deadline or rospy.is_shutdown():
            client.cancel_goal()
            if on_cancel is not None:
                on_cancel()
            return False, f"{name} goal cancelled: {should_stop() or f'timed out after {timeout_s:.0f} s'}"
    state, text = client.get_state(), client.get_goal_status_text()
    return state == GoalStatus.SUCCEEDED, f"{name} {STATE_NAMES.get(state, state)}: {text}"


class GoalHandles:
    """An ActionServer's goal handles filed under the node's own task ids, thread-safe.

    The goal callback files a handle under the same lock the worker looks it up
    under, so a worker that starts the task at once never finds it without its handle.
    """

    def __init__(self) -> None:
        self._handles: dict[int, object] = {}
        self._lock = threading.RLock()

    def file(self, handle, add_task):
        """Run `add_task()` (it returns a task with a `task_id`) and file `handle` under that id,
        both under the lock; the task."""
        with self._lock:
            task = add_task()
            self._handles[task.task_id] = handle
            return task

    def get(self, task_id: int):
        with self._lock:
            return self._handles.get(task_id)

    def pop(self, task_id: int):
        with self._lock:
            return self._handles.pop(task_id, None)

    def accept(self, task_id: int, text: str) -> None:
        """Accept the task's goal if it is still pending (a goal cancelled meanwhile is left alone)."""
        handle = self.get(task_id)
        if handle is not None and handle.get_goal_status().status == GoalStatus.PENDING:
            handle.set_accepted(text)

    def feedback(self, task_id: int, feedback) -> None:
        """Publish `feedback` on the task's goal, if it has one."""
        handle = self.get(task_id)
        if handle is not None:
            handle.publish_feedback(feedback)

    def close(self, task_id: int, closing: str, result, text: str) -> None:
        """End the task's goal as `closing` ("succeeded", "aborted", "canceled") and forget it."""
        handle = self.pop(task_id)
        if handle is not None:
            getattr(handle, f"set_{closing}")(result, text)

    def task_ids_of(self, goal_id: str) -> list[int]:
        """The task ids whose handle carries the actionlib goal id `goal_id`."""
        with self._lock:
            return [
                task_id for task_id, handle in self._handles.items() if handle.get_goal_id().id == goal_id
            ]
