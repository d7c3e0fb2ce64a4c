"""The search order finds what a search looks for sooner than the shortest tour does."""

import numpy as np
import pytest

from movement.exploration import tour_order
from movement.search_order import done_times, expected_find_s, search_order


def straight_lengths(points: np.ndarray) -> np.ndarray:
    return np.hypot(*(points[:, None, :] - points[None, :, :]).transpose(2, 0, 1))


def test_the_heavy_goal_comes_first_even_when_it_is_further():
    """Start at 0; goal 1 is 1 m east and owns little, goal 2 is 1.5 m west and owns most."""
    points = np.array([[0.0, 0.0], [1.0, 0.0], [-1.5, 0.0]])
    lengths = straight_lengths(points)
    weights, look = np.array([0.0, 0.1, 0.9]), np.array([0.0, 5.0, 5.0])
    assert tour_order(lengths) == [1, 2], "the shortest tour goes east first"
    order = search_order(lengths, weights, look, 0.25, tour_order(lengths))
    assert order == [2, 1]
    assert done_times(order, lengths, look, 0.25).tolist() == pytest.approx([11.0, 26.0])
    assert expected_find_s(order, lengths, weights, look, 0.25) == pytest.approx(0.9 * 11.0 + 0.1 * 26.0)


@pytest.mark.parametrize("seed", range(5))
def test_never_slower_to_find_than_the_shortest_tour_and_always_a_permutation(seed):
    rng = np.random.default_rng(seed)
    points = rng.uniform(-3.0, 3.0, size=(16, 2))
    lengths = straight_lengths(points)
    weights = np.concatenate([[0.0], rng.exponential(1.0, 15) * (rng.uniform(size=15) > 0.3)])
    look = np.concatenate([[0.0], rng.uniform(2.0, 12.0, 15)])
    shortest = tour_order(lengths)
    order = search_order(lengths, weights, look, 0.25, shortest)
    assert sorted(order) == list(range(1, 16))
    found, baseline = (expected_find_s(o, lengths, weights, look, 0.25) for o in (order, shortest))
    assert found <= baseline + 1e-9
    assert found < 0.95 * baseline, f"seed {seed}: {found:.1f} s against {baseline:.1f} s"


def test_a_goal_that_owns_nothing_is_not_visited_first():
    points = np.array([[0.0, 0.0], [0.5, 0.0], [2.0, 0.0], [2.5, 0.0]])
    lengths = straight_lengths(points)
    order = search_order(lengths, np.array([0.0, 0.0, 1.0, 1.0]), np.full(4, 6.0), 0.25, tour_order(lengths))
    assert order == [2, 3, 1], "its look-around would only delay the others"


def test_one_goal_or_none():
    assert search_order(np.zeros((1, 1)), np.zeros(1), np.zeros(1), 0.25, []) == []
    assert search_order(np.array([[0.0, 1.0], [1.0, 0.0]]), np.ones(2), np.ones(2), 0.25, [1]) == [1]
