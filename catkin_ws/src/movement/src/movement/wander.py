"""Which exploration goals a wander still has to visit (the wander task, docs/movement.md).

A wander is cancelled whenever the brain finds what it needs, so the plan
remembers the goals done in the current pass: the next wander goes on with the
rest, and once every goal is done the following wander starts a new pass.

The plan is also what a respawned movement controller must not forget: `record`
gives it as plain data for the parameter server (each change is announced through
`on_change`), and `resume` takes it back, so a node killed mid-tour goes on with the
goals it had left instead of touring the arena again from the first.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator

from erazem_ros.saved_state import saved_by_this_launch, tagged


class WanderPlan:
    """Exploration goals (x, y, yaw) or (x, y, yaw, turn: the look-around in radians) in tour
    order and the ones done in this pass."""

    def __init__(
        self,
        goals: list[tuple[float, ...]] | None = None,
        on_change: Callable[[WanderPlan], None] | None = None,
    ):
        self.goals: list[tuple[float, ...]] = []
        self.done: set[int] = set()
        self.passes = 0
        self.planning = False  # a tour is being planned from a new map (in the controller's thread)
        self.on_change = on_change
        self.set_goals(goals or [])

    def _changed(self) -> None:
        if self.on_change is not None:
            self.on_change(self)

    def set_goals(self, goals: list[tuple[float, ...]]) -> None:
        """New goals (a new map): the pass starts again."""
        self.goals = [tuple(float(v) for v in goal) for goal in goals]
        self.done.clear()
        self._changed()

    def remaining(
        self, reorder: Callable[[list[int]], list[int]] | None = None
    ) -> Iterator[tuple[int, tuple[float, ...]]]:
        """(index, goal) not yet done in this pass, in tour order or in the order `reorder`
        gives the indices left (a tour from where the robot stands); a finished pass starts over."""
        if self.goals and len(self.done) >= len(self.goals):
            self.done.clear()
            self.passes += 1
            self._changed()
        pending = [index for index in range(len(self.goals)) if index not in self.done]
        if reorder is not None and len(pending) > 1:
            order = reorder(pending)
            if sorted(order) == pending:
                pending = order
        for index in pending:
            if index not in self.done:
                yield index, self.goals[index]

    def mark_done(self, index: int) -> None:
        """Goal `index` was visited or skipped in this pass."""
        self.done.add(index)
        self._changed()

    def finish_pass(self) -> None:
        """Every goal was tried: the next wander starts a new pass."""
        self.done = set(range(len(self.goals)))
        self._changed()

    def record(self, run_id: str) -> dict:
        """The plan as plain data (parameter-server types), tagged with the launch's run id."""
        return tagged(
            {"goals": [list(goal) for goal in self.goals], "done": sorted(self.done), "passes": self.passes},
            run_id,
        )

    def resume(self, record: object, run_id: str) -> bool:
        """Take over a plan `record` saved by this launch; False (and no change) for any other.

        A record from another launch (a master that outlived it) is ignored, and so is a
        torn one: goals that are not finite [x, y, yaw] or [x, y, yaw, turn], done indices
        outside them, or a negative pass count.
        """
        if not saved_by_this_launch(record, run_id):
            return False
        try:
            goals = [tuple(float(v) for v in goal) for goal in record["goals"]]
            done = {int(index) for index in record["done"]}
            passes = int(record["passes"])
        except (KeyError, TypeError, ValueError):
            return False
        if not goals or any(len(goal) not in (3, 4) or not all(map(math.isfinite, goal)) for goal in goals):
            return False
        if passes < 0 or any(not 0 <= index < len(goals) for index in done):
            return False
        self.goals, self.done, self.passes = goals, done, passes
        self._changed()
        return True
