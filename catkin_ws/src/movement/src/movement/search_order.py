"""The order of a search tour: what it may find, found soonest (docs/movement.md).

The shortest tour (2-opt on path lengths) finishes looking soonest, but a search
ends when it finds what it looks for, so what counts is how soon each place is
looked at. Each goal has a weight, the share of what may be found that it is the
one to look at (its own wall fronts and floor, `exploration.detection_weights`),
and a time: driving there at `drive_mps` along the path, then looking
(`look_s`). The order minimises the weighted sum of the times at which the
goals are done, the expected time to find something placed as the weights say
(a traveling-repairman objective). It starts from the greedy tour (next the goal
with the most weight per second from here) and from the shortest tour, improves
each by moving one goal elsewhere and by reversing a stretch while either
lowers the sum, and keeps the better. A goal with no weight is looked at on
the way, never first.
"""

from __future__ import annotations

import numpy as np

WEIGHT_FLOOR = 1e-3
"""Weight added to every goal (relative to the heaviest): goals that own nothing still go by the
shortest way among themselves instead of in any order."""


def done_times(order: list[int], lengths: np.ndarray, look_s: np.ndarray, drive_mps: float) -> np.ndarray:
    """Seconds from the start (node 0) at which each goal of `order` is done (arrived and looked)."""
    nodes = [0, *order]
    legs = lengths[nodes[:-1], nodes[1:]] / drive_mps + look_s[order]
    return np.cumsum(legs)


def expected_find_s(
    order: list[int], lengths: np.ndarray, weights: np.ndarray, look_s: np.ndarray, drive_mps: float
) -> float:
    """Weighted mean of the goals' done times: the expected time to find a thing placed as `weights` say."""
    w = weights[order]
    return float((done_times(order, lengths, look_s, drive_mps) * w).sum() / max(w.sum(), 1e-12))


def _greedy(lengths: np.ndarray, weights: np.ndarray, look_s: np.ndarray, drive_mps: float) -> list[int]:
    left = list(range(1, len(lengths)))
    order, here = [], 0
    while left:
        rates = weights[left] / (lengths[here, left] / drive_mps + look_s[left] + 1e-9)
        here = left.pop(int(np.argmax(rates)))
        order.append(here)
    return order


def _improved(order: list[int], cost, max_passes: int) -> tuple[list[int], float]:
    """Local search on `cost(order)`: move one goal elsewhere (or-opt), reverse a stretch (2-opt)."""
    best = cost(order)
    count = len(order)
    for _ in range(max_passes):
        improved = False
        for i in range(count):
            for j in range(count):
                if i == j:
                    continue
                moved = order[:i] + order[i + 1 :]
                moved.insert(j, order[i])
                value = cost(moved)
                if value < best - 1e-9:
                    order, best, improved = moved, value, True
        for i in range(count - 1):
            for j in range(i + 2, count + 1):
                reversed_ = order[:i] + order[i:j][::-1] + order[j:]
                value = cost(reversed_)
                if value < best - 1e-9:
                    order, best, improved = reversed_, value, True
        if not improved:
            break
    return order, best


def search_order(
    lengths: np.ndarray,
    weights: np.ndarray,
    look_s: np.ndarray,
    drive_mps: float,
    shortest: list[int],
    max_passes: int = 20,
) -> list[int]:
    """Goals 1..N-1 (nodes of `lengths`, node 0 the start) in the order that finds soonest.

    `weights` and `look_s` are per node (node 0's unused); `shortest` is the shortest tour's
    order, one of the two starts. Returns a permutation of 1..N-1."""
    lengths = np.asarray(lengths, dtype=float)
    if len(lengths) <= 2:
        return list(range(1, len(lengths)))
    weights = np.asarray(weights, dtype=float)
    weights = np.maximum(weights, 0.0) + WEIGHT_FLOOR * max(float(weights.max()), 1.0)
    look_s = np.asarray(look_s, dtype=float)

    def cost(order: list[int]) -> float:
        return float((done_times(order, lengths, look_s, drive_mps) * weights[order]).sum())

    starts = [_greedy(lengths, weights, look_s, drive_mps), list(shortest)]
    results = [_improved(start, cost, max_passes) for start in starts]
    return min(results, key=lambda result: result[1])[0]
