"""Robust estimators for combining repeated detections of one object.

A plain running mean lets a single bad detection (a wrong depth while the
robot turns) drag an object, and its approach point, by a large fraction of
the error. These estimators ignore such detections instead: the geometric
median has a 50 % breakdown point, and the trimmed mean averages only the
detections near it.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence

import numpy as np

from erazem_geometry.transforms import normalize_angle


def geometric_median(
    points: np.ndarray, weights: np.ndarray | None = None, tol: float = 1e-7, max_iter: int = 200
) -> np.ndarray:
    """Point minimising the (weighted) sum of Euclidean distances to `points` (N x D).

    Weiszfeld's iteration with the Vardi-Zhang step where the estimate lands
    on a data point, so it converges even when it coincides with one. `weights`
    (N, positive; default all 1) count each point that many times.
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    if pts.shape[0] == 0:
        raise ValueError("geometric_median needs at least one point")
    w = np.ones(pts.shape[0]) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != (pts.shape[0],) or not np.all(w > 0.0):
        raise ValueError(f"geometric_median needs one positive weight per point, got {w}")
    if pts.shape[0] <= 2:
        return (w[:, None] * pts).sum(axis=0) / w.sum()
    estimate = np.median(pts, axis=0)
    for _ in range(max_iter):
        dist = np.linalg.norm(pts - estimate, axis=1)
        at_point = dist < 1e-12
        pull_weights = w[~at_point] / dist[~at_point]
        if pull_weights.size == 0:
            return estimate
        weighted_mean = (pull_weights[:, None] * pts[~at_point]).sum(axis=0) / pull_weights.sum()
        coincident = float(w[at_point].sum())
        if coincident:
            pull = np.linalg.norm((pull_weights[:, None] * (pts[~at_point] - estimate)).sum(axis=0))
            if pull <= coincident:
                return estimate
            share = coincident / pull
            new = (1.0 - share) * weighted_mean + share * estimate
        else:
            new = weighted_mean
        if np.linalg.norm(new - estimate) < tol:
            return new
        estimate = new
    return estimate


def trimmed_centre(
    points: np.ndarray, inlier_distance: float, weights: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(Weighted) mean of the points within `inlier_distance` of their (weighted) geometric median.

    Returns (centre, inlier mask). When no point lies that close (a cluster
    spread wider than the threshold) the points nearest the median are the
    inliers, so there is always at least one.
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    w = np.ones(pts.shape[0]) if weights is None else np.asarray(weights, dtype=float)
    median = geometric_median(pts, w)
    dist = np.linalg.norm(pts - median, axis=1)
    inliers = dist <= max(inlier_distance, float(dist.min()))
    return (w[inliers, None] * pts[inliers]).sum(axis=0) / w[inliers].sum(), inliers


def turn_weight(turn_rate: float, turn_rate_scale: float) -> float:
    """Weight of a detection taken while the base turned at `turn_rate` (rad/s): 1 standing,
    1 / (1 + (rate / scale)^2) in a turn (scale 0: every detection weighs 1).

    A depth image stamped off its capture by dt places an object at range r off by about
    rate x dt x r across the view, so a detection's position error grows with the turn
    rate; the frames of one turn (ten a second) would otherwise outvote the few taken
    standing (one a second through the detectors' view gate)."""
    if turn_rate_scale <= 0.0:
        return 1.0
    return 1.0 / (1.0 + (turn_rate / turn_rate_scale) ** 2)


def circular_mean(angles: Iterable[float]) -> float:
    """Mean direction of angles (radians), in (-pi, pi]."""
    values = np.asarray(list(angles), dtype=float)
    if values.size == 0:
        raise ValueError("circular_mean needs at least one angle")
    return float(np.arctan2(np.sin(values).mean(), np.cos(values).mean()))


def circular_medoid(angles: Sequence[float]) -> float:
    """The given angle with the least summed angular distance to all others.

    Robust where a circular mean is not: directions from opposite sides of an
    object cancel in a mean but not here, and the result is a direction that
    was actually observed.
    """
    values = np.asarray(angles, dtype=float)
    if values.size == 0:
        raise ValueError("circular_medoid needs at least one angle")
    spread = np.abs(normalize_angle(values[:, None] - values[None, :]))
    return float(values[int(np.argmin(np.atleast_2d(spread).sum(axis=1)))])


def robust_direction(angles: Sequence[float], inlier_angle: float) -> tuple[float, np.ndarray]:
    """Circular mean of the angles within `inlier_angle` of their circular medoid.

    Returns (direction, inlier mask).
    """
    values = np.asarray(angles, dtype=float)
    medoid = circular_medoid(values)
    inliers = np.abs(normalize_angle(values - medoid)) <= inlier_angle
    return circular_mean(values[np.atleast_1d(inliers)]), np.atleast_1d(inliers)


def majority_vote(labels: Iterable[str], ignored: Iterable[str] = ("",)) -> tuple[str, dict[str, int]]:
    """Most frequent label and the vote counts (in first-seen order).

    Ties go to the label seen first, so the result does not depend on hash
    order. Labels in `ignored` (e.g. "unknown" from an unsure classifier)
    win only when nothing else was voted; the empty label never wins over a
    real one and is not counted.
    """
    counts = Counter(label for label in labels if label)
    skip = set(ignored)
    candidates = [label for label in counts if label not in skip] or list(counts)
    if not candidates:
        return "", {}
    best = max(candidates, key=lambda label: counts[label])
    return best, dict(counts)
