"""Commands from rospy's threads, applied by the simulator's own loop (it is single-threaded).

Topic callbacks `put` a (kind, message) pair; a service asks for a world change with
`request_change`, which waits (wall time) for the loop to run it and returns its
(success, message). The loop calls `drain` every step.
"""

from __future__ import annotations

import math
import queue
from collections.abc import Callable
from dataclasses import dataclass

CHANGE = "change"
# the world changes a /sim service asks for: (service, its event, the Simulator method, request fields)
WORLD_CHANGES = (
    ("/sim/teleport_robot", "teleported", "teleport_robot", ("x", "y", "yaw")),
    ("/sim/place_object", "object_placed", "place_object", ("object", "x", "y")),
)


@dataclass(frozen=True)
class WorldChange:
    """A /sim service call waiting for the loop: `change(*args)` returns the text of what it did."""

    service: str
    event: str
    change: Callable[..., str]
    args: tuple
    reply: queue.Queue


class Inbox:
    def __init__(self, change_timeout_s: float) -> None:
        self.change_timeout_s = change_timeout_s
        self._queue: queue.Queue = queue.Queue()

    def put(self, kind: str, message) -> None:
        self._queue.put((kind, message))

    def request_change(self, service: str, event: str, change: Callable[..., str], *args) -> tuple[bool, str]:
        """Run `change(*args)` in the loop and wait for it: (success, message)."""
        reply: queue.Queue = queue.Queue()
        self.put(CHANGE, WorldChange(service, event, change, args, reply))
        try:
            return reply.get(timeout=self.change_timeout_s)
        except queue.Empty:
            return False, f"the simulator loop did not take the change within {self.change_timeout_s:.0f} s"

    def service_handler(self, service: str, event: str, change: Callable[..., str], fields: tuple[str, ...]):
        """A service callback that runs `change` with the request's `fields` in the loop."""
        return lambda request: self.request_change(
            service, event, change, *(getattr(request, f) for f in fields)
        )

    def drain(self, handle: Callable[[str, object], None], on_bad: Callable[[str, Exception], None]) -> None:
        """`handle(kind, message)` for everything queued; a ValueError or TypeError goes to `on_bad`."""
        while True:
            try:
                kind, message = self._queue.get_nowait()
            except queue.Empty:
                return
            try:
                handle(kind, message)
            except (ValueError, TypeError) as error:
                on_bad(kind, error)


def apply_command(
    sim, answers, kind: str, msg, publish_event: Callable[[dict], None]
) -> tuple[bool, str] | None:
    """Apply one queued command to the simulator (`sim`, its people's `answers` on their way);
    for a world change (success, what to log). A malformed command raises ValueError or TypeError."""
    if kind == "cmd_vel":
        values = (msg.linear.x, msg.angular.z)
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"/cmd_vel with non-finite values {values}")
        sim.command_velocity(*values)
    elif kind == "arm":
        sim.command_arm(
            list(msg.joint_names), [(list(p.positions), p.time_from_start.to_sec()) for p in msg.points]
        )
    elif kind == "say":
        publish_event({"event": "heard", "text": msg.data})
        answer = sim.say(msg.data)
        if answer is not None:
            answers.add(sim.time, *answer)
    elif kind == "shown":
        sim.image_shown()
    elif kind == CHANGE:
        done, text = apply_change(msg, publish_event)
        return done, text if done else f"refused {msg.service}: {text}"
    return None


def apply_change(request: WorldChange, publish_event: Callable[[dict], None]) -> tuple[bool, str]:
    """Run a world change in the loop: on success its event is published, then the caller
    answered; (success, text of what it did or why it was refused)."""
    try:
        text = request.change(*request.args)
    except ValueError as error:
        request.reply.put((False, str(error)))
        return False, str(error)
    publish_event({"event": request.event, "text": text})
    request.reply.put((True, text))
    return True, text
