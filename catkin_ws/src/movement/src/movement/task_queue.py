"""The movement controller's ordered task queue (docs/movement.md): tasks run one by one.

The brain adds tasks at the end or "now" (before every queued task, pre-empting
the running one, which goes back to the queue's front right after the new task),
cancels a queued or the running task, and reorders the queue. Every task ends
exactly once, reported through the `on_done` callback with an `Outcome`
(success, cancelled, or failure with a reason). A task that asks to be moved
to the end of the queue (an approach that failed all its retries) is moved
once; when it asks again it ends as failed. No ROS here: a runner thread in the
node calls `start_next` / `finish_current`, and the task code polls
`stop_reason` to know when to stop.
"""

from __future__ import annotations

import itertools
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

PLACEMENT_END = "end"
PLACEMENT_NOW = "now"
STOP_CANCELLED = "cancelled"
STOP_PREEMPTED = "preempted"


@dataclass
class Task:
    """One queued task: what to do (`kind`, `payload`) and its history in the queue."""

    kind: str
    payload: Any = None
    label: str = ""
    task_id: int = 0
    moved_to_end: int = 0  # times the task was moved to the queue's end after failing
    retries: int = 0  # retries so far, over all its runs

    def describe(self) -> dict:
        """JSON-friendly summary for the queue topic."""
        return {
            "id": self.task_id,
            "kind": self.kind,
            "label": self.label,
            "retries": self.retries,
            "moved_to_end": self.moved_to_end,
        }


@dataclass
class Outcome:
    """How one run of a task ended."""

    success: bool
    reason: str = ""
    cancelled: bool = False
    preempted: bool = False  # stopped for a "now" task; it runs again later
    move_to_end: bool = False  # failed for now: try again after the other tasks
    retries: int = 0  # retries during this run


@dataclass
class _State:
    pending: list[Task] = field(default_factory=list)
    current: Task | None = None
    stop: str | None = None  # why the current task must stop, if it must


class TaskQueue:
    """Thread-safe ordered queue; `on_done(task, outcome)` is called once per finished task."""

    def __init__(self, on_done: Callable[[Task, Outcome], None], on_change: Callable[[], None] | None = None):
        self._on_done = on_done
        self._on_change = on_change or (lambda: None)
        self._state = _State()
        self._lock = threading.Lock()
        self._wake = threading.Condition(self._lock)
        self._ids = itertools.count(1)

    # ---- the brain's side ------------------------------------------------
    def add(self, kind: str, payload: Any = None, label: str = "", placement: str = PLACEMENT_END) -> Task:
        """Queue a task at the end, or "now": first in line, pre-empting the running task."""
        if placement not in (PLACEMENT_END, PLACEMENT_NOW):
            raise ValueError(f"placement must be '{PLACEMENT_END}' or '{PLACEMENT_NOW}', got {placement!r}")
        task = Task(kind, payload, label, next(self._ids))
        with self._wake:
            if placement == PLACEMENT_NOW:
                self._state.pending.insert(0, task)
                if self._state.current is not None and self._state.stop is None:
                    self._state.stop = STOP_PREEMPTED
            else:
                self._state.pending.append(task)
            self._wake.notify_all()
        self._on_change()
        return task

    def cancel(self, task_id: int) -> bool:
        """Cancel a queued task (removed, reported cancelled now) or the running one (asked to stop)."""
        removed = None
        with self._wake:
            current = self._state.current
            if current is not None and current.task_id == task_id:
                self._state.stop = STOP_CANCELLED
                self._wake.notify_all()
                return True
            for i, task in enumerate(self._state.pending):
                if task.task_id == task_id:
                    removed = self._state.pending.pop(i)
                    break
        if removed is None:
            return False
        self._on_done(removed, Outcome(False, "cancelled while queued", cancelled=True))
        self._on_change()
        return True

    def move(self, task_id: int, index: int) -> bool:
        """Put a queued task at position `index` of the pending list (clamped)."""
        with self._lock:
            pending = self._state.pending
            for i, task in enumerate(pending):
                if task.task_id == task_id:
                    pending.insert(max(0, min(index, len(pending) - 1)), pending.pop(i))
                    break
            else:
                return False
        self._on_change()
        return True

    def cancel_all(self) -> None:
        """Cancel every queued task and the running one."""
        with self._lock:
            ids = [t.task_id for t in self._state.pending]
            if self._state.current is not None:
                ids.insert(0, self._state.current.task_id)
        for task_id in ids:
            self.cancel(task_id)

    # ---- the runner's side -----------------------------------------------
    def start_next(self, wait_s: float = 0.0) -> Task | None:
        """The next task, now current (None when the queue stays empty for `wait_s` seconds)."""
        with self._wake:
            if self._state.current is not None:
                raise RuntimeError("start_next while a task is running: call finish_current first")
            if not self._state.pending and wait_s > 0.0:
                self._wake.wait(wait_s)
            if not self._state.pending:
                return None
            self._state.current = self._state.pending.pop(0)
            self._state.stop = None
            task = self._state.current
        self._on_change()
        return task

    def stop_reason(self) -> str | None:
        """Why the running task must stop ("cancelled", "preempted"), or None to go on."""
        with self._lock:
            return self._state.stop

    def finish_current(self, outcome: Outcome) -> None:
        """End the running task's run: report it, or put it back (pre-empted, moved to the end)."""
        report = None
        with self._wake:
            task = self._state.current
            if task is None:
                raise RuntimeError("finish_current without a running task")
            stop = self._state.stop
            self._state.current, self._state.stop = None, None
            task.retries += outcome.retries
            if stop == STOP_CANCELLED and not outcome.success:
                report = Outcome(False, outcome.reason or "cancelled", cancelled=True, retries=task.retries)
            elif outcome.preempted or (stop == STOP_PREEMPTED and not outcome.success):
                # the "now" task sits at the front: the pre-empted one goes right after it
                self._state.pending.insert(1 if self._state.pending else 0, task)
            elif outcome.move_to_end and task.moved_to_end == 0:
                task.moved_to_end += 1
                self._state.pending.append(task)
            elif outcome.move_to_end:
                reason = f"failed again after being moved to the end of the queue: {outcome.reason}"
                report = Outcome(False, reason, retries=task.retries)
            else:
                report = Outcome(outcome.success, outcome.reason, retries=task.retries)
            self._wake.notify_all()
        if report is not None:
            self._on_done(task, report)
        self._on_change()

    # ---- inspection --------------------------------------------------------
    def snapshot(self) -> dict:
        """The running task and the pending ones, in order (JSON-friendly)."""
        with self._lock:
            current = self._state.current
            return {
                "current": current.describe() if current is not None else None,
                "stopping": self._state.stop,
                "pending": [task.describe() for task in self._state.pending],
            }

    def find(self, task_id: int) -> Task | None:
        with self._lock:
            if self._state.current is not None and self._state.current.task_id == task_id:
                return self._state.current
            return next((t for t in self._state.pending if t.task_id == task_id), None)
