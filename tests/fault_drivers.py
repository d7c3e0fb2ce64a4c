"""Faults injected into a running mission, each when the brain enters a given state.

The integration tests (mission_restarts, mission_world_changes, nav_default_world's
kidnap) and bench/bench_faults.py share these. A `Watch` follows what the mission
does (brain states, /sim/events, the true pose, trusted wells and rings); each driver's
`poll` looks at it and, once its moment has come, acts through the simulator's
/sim services or by SIGKILLing a node, and records what it did in `done`.
Only tests and benchmarks use this: it reads /sim/* and the world file.
"""

from __future__ import annotations

import json
import math
import os
import signal
import threading
import time
from collections.abc import Callable

from support import node_pid


class Watch:
    """Brain states, simulator events, the latest true pose and trusted wells and rings of a mission."""

    def __init__(self, rospy):
        from nav_msgs.msg import Odometry
        from std_msgs.msg import String

        from erazem_msgs.msg import ObjectDetection

        self.rospy = rospy
        self.lock = threading.Lock()
        self.states: list[str] = []
        self.timeline: list[tuple[float, str]] = []  # (sim s, state) of every state the brain entered
        self.entered: dict[str, float] = {}  # state -> sim time the brain first entered it
        self.events: list[dict] = []
        self.truth = None  # nav_msgs/Odometry
        self.trusted: dict[str, list] = {"cylinder": [], "ring": []}  # type -> robustifier messages
        self.movement_task: dict | None = None  # the movement controller's running task (/movement/queue)
        self._subs = [
            rospy.Subscriber("/brain/state", String, self._on_state, queue_size=20),
            rospy.Subscriber("/sim/events", String, self._on_event, queue_size=100),
            rospy.Subscriber("/sim/ground_truth", Odometry, self._on_truth, queue_size=5),
            rospy.Subscriber("/cylinder_detections", ObjectDetection, self._on_trusted, queue_size=50),
            rospy.Subscriber("/ring_detections", ObjectDetection, self._on_trusted, queue_size=50),
            rospy.Subscriber("/movement/queue", String, self._on_queue, queue_size=5),
        ]

    def _on_state(self, msg) -> None:
        with self.lock:
            self.states.append(msg.data)
            self.timeline.append((self.rospy.get_time(), msg.data))
            self.entered.setdefault(msg.data, self.rospy.get_time())

    def _on_event(self, msg) -> None:
        with self.lock:
            self.events.append(json.loads(msg.data))

    def _on_truth(self, msg) -> None:
        self.truth = msg

    def _on_queue(self, msg) -> None:
        self.movement_task = json.loads(msg.data).get("current")

    def _on_trusted(self, msg) -> None:
        with self.lock:
            self.trusted.setdefault(msg.type, []).append(msg)

    @property
    def state(self) -> str:
        with self.lock:
            return self.states[-1] if self.states else ""

    def seen(self, states: tuple[str, ...], since: float | None = None) -> bool:
        """Whether the brain has entered any of `states` so far (at or after sim time `since`, if given)."""
        if since is None:
            return self.first_entered(states) is not None
        with self.lock:
            return any(t >= since and state in states for t, state in self.timeline)

    def seen_in_turn(self, first: tuple[str, ...], then: tuple[str, ...], since: float | None = None) -> bool:
        """Whether the brain has entered one of `first` (at or after `since`) and one of `then` after it."""
        with self.lock:
            timeline = [(t, state) for t, state in self.timeline if since is None or t >= since]
        entered_first = [t for t, state in timeline if state in first]
        return bool(entered_first) and any(t >= entered_first[0] and state in then for t, state in timeline)

    def first_entered(self, states: tuple[str, ...]) -> float | None:
        """Sim time the brain first entered any of `states`; None if it has not yet."""
        with self.lock:
            times = [self.entered[s] for s in states if s in self.entered]
        return min(times, default=None)

    def true_pose(self) -> tuple[float, float, float] | None:
        return pose_of(self.truth)

    def stop(self) -> None:
        for sub in self._subs:
            sub.unregister()


def pose_of(odometry) -> tuple[float, float, float] | None:
    """(x, y, yaw) of a nav_msgs/Odometry of the planar robot; None for None."""
    if odometry is None:
        return None
    p, q = odometry.pose.pose.position, odometry.pose.pose.orientation
    return p.x, p.y, 2.0 * math.atan2(q.z, q.w)


FINAL_STATES = ("DONE", "FAILED")


def run_until_final(
    watch: Watch, step: Callable[[], None], wall_limit_s: float, running: Callable[[], bool] = lambda: True
) -> float:
    """Call `step` every 0.2 s until the brain ends (DONE or FAILED), `running()` turns false or
    `wall_limit_s` passes; the wall seconds it took."""
    started = time.monotonic()
    while time.monotonic() - started < wall_limit_s and running() and watch.state not in FINAL_STATES:
        step()
        time.sleep(0.2)
    return time.monotonic() - started


def free_place_near(
    world, x: float, y: float, distance: float = 1.0, room: float = 0.35, first_angle: float = 0.0
):
    """A place `distance` from (x, y) with `room` to the walls and the wells, or None; the
    directions are tried anticlockwise from `first_angle` (rad, in the map frame)."""
    from erazem_world.maps import world_occupancy

    grid = world_occupancy(world)
    for k in range(16):
        angle = first_angle + k * math.pi / 8
        px, py = x + distance * math.cos(angle), y + distance * math.sin(angle)
        wells_clear = all(math.hypot(px - c.x, py - c.y) - c.radius > room for c in world.cylinders)
        if grid.clearance(px, py) >= room and wells_clear:
            return px, py
    return None


class KillNode:
    """SIGKILL `node` once the brain has been in `when` for `after_s` sim s (roslaunch respawns it)."""

    def __init__(self, node: str, when: tuple[str, ...], after_s: float = 0.0):
        self.node, self.when, self.after_s, self.done = node, when, after_s, {}

    def poll(self, watch: Watch) -> None:
        entered = watch.first_entered(self.when)
        if self.done or entered is None or watch.rospy.get_time() < entered + self.after_s:
            return
        pid = node_pid(self.node)
        if pid is None:
            return  # not up (yet, or being respawned): try again next poll
        os.kill(pid, signal.SIGKILL)
        self.done = {"killed": self.node, "pid": pid, "in": watch.state, "sim_s": watch.rospy.get_time()}


def wall_place_near(world, x: float, y: float, distance: float = 1.5, room: float = 0.35):
    """A place about `distance` (up to 1 m more) from (x, y) where a ring can hang: 8-16 cm in
    front of a wall, `room` for the robot 0.6 m out from it, 0.6 m from every other ring, face
    and well (the object at (x, y) is the one to move). None when the world has no such place."""
    from erazem_world.maps import world_occupancy

    grid = world_occupancy(world)
    hung = [(r.x, r.y) for r in world.rings] + [(p.x, p.y) for p in world.people]
    hung += [(c.x, c.y) for c in world.cylinders]
    hung = [h for h in hung if math.dist(h, (x, y)) > 1e-6]
    outward = [(math.cos(k * math.pi / 8), math.sin(k * math.pi / 8)) for k in range(16)]
    for radius in [distance + 0.05 * i for i in range(21)]:
        for k in range(64):
            px, py = x + radius * math.cos(k * math.pi / 32), y + radius * math.sin(k * math.pi / 32)
            if not 0.08 <= grid.clearance(px, py) <= 0.16:  # the map is 5 cm cells
                continue
            if any(math.hypot(px - hx, py - hy) < 0.6 for hx, hy in hung):
                continue
            if any(grid.clearance(px + 0.6 * dx, py + 0.6 * dy) >= room for dx, dy in outward):
                return px, py
    return None


def trusted_near(
    watch: Watch, kind: str, colour: str, near: tuple[float, float] | None, radius: float
) -> bool:
    """Whether the robustifier of `kind` has sent the `colour` one (within `radius` of `near`, if given)."""
    with watch.lock:
        sent = [m for m in watch.trusted.get(kind, []) if m.color == colour]
    if near is None:
        return bool(sent)
    return any(
        math.hypot(m.object_pose.position.x - near[0], m.object_pose.position.y - near[1]) <= radius
        for m in sent
    )


class MoveTrusted:
    """Move the well or ring (`kind` cylinder | ring) of `colour` to `to` once it is trusted
    (within `radius` of `near`, when given) and the brain has entered `when`; with `after`,
    only once that driver has acted and the brain has entered `when` since; with `noticed`, only
    once the brain has entered one of those states since and `when` after it (it has noticed the
    earlier move: an object trusted at its new place while the brain still approached the old
    one does not count)."""

    def __init__(
        self,
        kind: str,
        colour: str,
        to: tuple[float, float],
        when: tuple[str, ...],
        after=None,
        near: tuple[float, float] | None = None,
        radius: float = 0.3,
        noticed: tuple[str, ...] = (),
    ):
        self.kind, self.colour, self.to, self.when, self.done = kind, colour, to, when, {}
        self.after, self.near, self.radius, self.noticed = after, near, radius, noticed

    def poll(self, watch: Watch) -> None:
        if self.done or (self.after is not None and not self.after.done):
            return
        since = self.after.done["sim_s"] if self.after is not None else None
        if not watch.seen(self.when, since):
            return
        if self.noticed and not watch.seen_in_turn(self.noticed, self.when, since):
            return
        if not trusted_near(watch, self.kind, self.colour, self.near, self.radius):
            return
        self.done = _move(watch, f"{self.kind}:{self.colour}", self.to)


class MoveDuringTask:
    """Move the ring or well (`kind`) of `colour` to `to` while the movement controller runs a
    task whose label contains `label` (after driver `after` has acted): e.g. during the fine
    approach to a ring's pick-up point, after the brain's look that it is still there, so the
    arm reaches for where the ring was. With `robot_near`, only while the robot truly stands
    within `radius` of that place (the task is for the object there, not for an older
    estimate elsewhere)."""

    def __init__(
        self,
        kind: str,
        colour: str,
        to: tuple[float, float],
        label: str,
        after=None,
        robot_near: tuple[float, float] | None = None,
        radius: float = 1.0,
    ):
        self.kind, self.colour, self.to, self.label, self.after = kind, colour, to, label, after
        self.robot_near, self.radius = robot_near, radius
        self.done: dict = {}

    def poll(self, watch: Watch) -> None:
        task = watch.movement_task
        if self.done or (self.after is not None and not self.after.done) or not task:
            return
        if self.label not in task.get("label", ""):
            return
        if self.robot_near is not None:
            pose = watch.true_pose()
            if pose is None or math.dist(pose[:2], self.robot_near) > self.radius:
                return
        self.done = _move(watch, f"{self.kind}:{self.colour}", self.to)


class DropCubeAhead:
    """Drop a cube `ahead` m in front of the driving robot once the brain has entered `when`."""

    def __init__(self, when: tuple[str, ...], ahead: tuple[float, ...] = (0.7, 0.9)):
        self.when, self.ahead, self.done = when, ahead, {}

    def poll(self, watch: Watch) -> None:
        pose, truth = watch.true_pose(), watch.truth
        if self.done or pose is None or not watch.seen(self.when) or truth.twist.twist.linear.x <= 0.1:
            return
        for ahead in self.ahead:
            x, y = pose[0] + ahead * math.cos(pose[2]), pose[1] + ahead * math.sin(pose[2])
            reply = _place(watch.rospy, "cube", x, y)
            if reply.success:
                self.done = {"dropped": reply.message, "in": watch.state, "sim_s": watch.rospy.get_time()}
                return


class Kidnap:
    """Teleport the robot `distance` m to a free place once the brain has entered `when`;
    the first direction tried is `first_angle` (rad, map frame), the next free one after it."""

    def __init__(self, world, when: tuple[str, ...], distance: float = 1.0, first_angle: float = 0.0):
        self.world, self.when, self.distance, self.first_angle, self.done = (
            world,
            when,
            distance,
            first_angle,
            {},
        )

    def poll(self, watch: Watch) -> None:
        pose = watch.true_pose()
        if self.done or pose is None or not watch.seen(self.when):
            return
        place = free_place_near(self.world, pose[0], pose[1], self.distance, first_angle=self.first_angle)
        if place is None:
            return
        from erazem_msgs.srv import SimTeleport

        reply = watch.rospy.ServiceProxy("/sim/teleport_robot", SimTeleport)(*place, pose[2])
        if reply.success:
            self.done = {"teleported": reply.message, "in": watch.state, "sim_s": watch.rospy.get_time()}


def _place(rospy, name: str, x: float, y: float):
    from erazem_msgs.srv import SimPlaceObject

    return rospy.ServiceProxy("/sim/place_object", SimPlaceObject)(name, x, y)


def _move(watch: Watch, name: str, to: tuple[float, float]) -> dict:
    """Move object `name` to `to`: the driver's `done` record, or {} when the simulator refused."""
    reply = _place(watch.rospy, name, *to)
    if not reply.success:
        return {}
    return {"moved": reply.message, "in": watch.state, "sim_s": watch.rospy.get_time()}


class LocalisationErrors:
    """The localiser's error against ground truth, sampled at 10 Hz wall in a thread: (sim s, m, rad)."""

    def __init__(self, rospy, watch: Watch):
        import tf2_ros

        self.rospy, self.watch = rospy, watch
        self.buffer = tf2_ros.Buffer()
        self.listener = tf2_ros.TransformListener(self.buffer)
        self.errors: list[tuple[float, float, float]] = []
        self.running = True
        self.thread = threading.Thread(target=self._sample, daemon=True)
        self.thread.start()

    def _sample(self) -> None:
        import tf2_ros

        from erazem_geometry.transforms import yaw_from_quaternion

        while self.running and not self.rospy.is_shutdown():
            truth = self.watch.truth
            pose = pose_of(truth)
            if pose is not None:
                try:
                    stamp = truth.header.stamp
                    t = self.buffer.lookup_transform("map", "base_footprint", stamp, self.rospy.Duration(0.3))
                    q, p = t.transform.rotation, t.transform.translation
                    yaw = yaw_from_quaternion(q.x, q.y, q.z, q.w)
                    self.errors.append(
                        (
                            stamp.to_sec(),
                            math.hypot(p.x - pose[0], p.y - pose[1]),
                            abs(math.remainder(yaw - pose[2], math.tau)),
                        )
                    )
                except tf2_ros.TransformException:
                    pass
            time.sleep(0.1)

    def stop(self) -> None:
        self.running = False
        self.thread.join(timeout=2.0)
