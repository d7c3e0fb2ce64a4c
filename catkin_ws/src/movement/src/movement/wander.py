"""Which exploration goals a wander still has to visit (report 3.4.1, wandering task).

A wander is cancelled whenever the brain finds what it needs, so the plan
remembers the goals done in the current pass: the next wander goes on with the
rest, and once every goal is done the following wander starts a new pass.
"""

from __future__ import annotations

from collections.abc import Iterator


class WanderPlan:
    """Exploration goals (x, y, yaw) in tour order and the ones done in this pass."""

    def __init__(self, goals: list[tuple[float, float, float]] | None = None):
        self.goals: list[tuple[float, float, float]] = []
        self.done: set[int] = set()
        self.passes = 0
        self.set_goals(goals or [])

    def set_goals(self, goals: list[tuple[float, float, float]]) -> None:
        """New goals (a new map): the pass starts again."""
        self.goals = [tuple(float(v) for v in goal) for goal in goals]
        self.done.clear()

    def remaining(self) -> Iterator[tuple[int, tuple[float, float, float]]]:
        """(index, goal) not yet done in this pass, in tour order; a finished pass starts over."""
        if self.goals and len(self.done) >= len(self.goals):
            self.done.clear()
            self.passes += 1
        for index, goal in enumerate(self.goals):
            if index not in self.done:
                yield index, goal

    def mark_done(self, index: int) -> None:
        """Goal `index` was visited or skipped in this pass."""
        self.done.add(index)

    def finish_pass(self) -> None:
        """Every goal was tried: the next wander starts a new pass."""
        self.done = set(range(len(self.goals)))
