"""Is a trusted object still where it was trusted? Raw detections seen on the way answer it.

The robustifiers trust an object once and re-send it for ever; a well that was
moved afterwards would stay trusted at its old place, and the coin would fall on
the floor. So before an arm task the brain checks the raw detections the camera
made since it set off towards the object: one of the same type and colour (or of
a colour not read) near the trusted position confirms it; none (or only far from
it) says it is gone.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from brain.memory import TrustedObject


@dataclass(frozen=True)
class Sighting:
    """One raw detection (map frame), as the brain keeps it for confirmation."""

    stamp: float
    type: str
    colour: str
    x: float
    y: float
    seen_from: tuple[float, float] | None = None  # the base's map position when the frame was taken
    turn_rate: float | None = None  # rad/s the base turned at when the frame was taken (None: unknown)


def may_be(sighting: Sighting, obj: TrustedObject, since: float, unknown_colours: tuple[str, ...]) -> bool:
    """Whether `sighting`, made at or after `since`, may be of `obj`: its type, and its colour or
    an unknown one (the ring detector's, when the camera turned too fast to read it)."""
    return (
        sighting.stamp >= since
        and sighting.type == obj.type
        and (sighting.colour == obj.colour or sighting.colour in unknown_colours)
    )


def confirmation(
    sightings: Iterable[Sighting],
    obj: TrustedObject,
    since: float,
    max_distance_m: float,
    unknown_colours: tuple[str, ...] = ("", "unknown"),
) -> tuple[bool, str]:
    """(confirmed, what was seen) from the sightings at or after `since`.

    A sighting of the same type whose colour is unknown (the ring detector's, when the camera
    turned too fast to read it) confirms too: the object is there, only its colour was not
    read this time. One of another known colour does not."""
    fresh = [s for s in sightings if s.stamp >= since and s.type == obj.type]
    same = [s for s in fresh if may_be(s, obj, since, unknown_colours)]
    distances = [math.hypot(s.x - obj.x, s.y - obj.y) for s in same]
    near = [d for d in distances if d <= max_distance_m]
    if near:
        return True, f"seen {len(near)} times within {max_distance_m:.2f} m of ({obj.x:.2f}, {obj.y:.2f})"
    if same:
        nearest = same[distances.index(min(distances))]
        return False, (
            f"seen only {min(distances):.2f} m from ({obj.x:.2f}, {obj.y:.2f}), at ({nearest.x:.2f}, {nearest.y:.2f})"
        )
    return (
        False,
        f"not seen near ({obj.x:.2f}, {obj.y:.2f}) on the way to it ({len(fresh)} {obj.type}s of other colours seen)",
    )


def fresh_sightings(
    sightings: Iterable[Sighting],
    obj: TrustedObject,
    since: float,
    max_distance_m: float,
    unknown_colours: tuple[str, ...] = ("", "unknown"),
    max_turn_rate: float = math.inf,
) -> list[tuple[float, float]]:
    """Where the sightings at or after `since` place `obj`: those of its type and colour (or of
    unknown colour) within `max_distance_m` of its estimate, taken while the base turned at most
    `max_turn_rate`.

    A frame taken in a fast turn is placed by the pose at its stamp: a depth image stamped
    100 ms after its capture put a ring 10 cm along its wall at 0.6 rad/s (gen_1074), and the
    ring detector sees every frame of a turn but one a second standing, so those frames
    outvoted the standing ones in the median and the hook missed three times."""
    return [
        (s.x, s.y)
        for s in sightings
        if may_be(s, obj, since, unknown_colours)
        and math.hypot(s.x - obj.x, s.y - obj.y) <= max_distance_m
        and (s.turn_rate is None or s.turn_rate <= max_turn_rate)
    ]


def median_point(points: Sequence[tuple[float, float]]) -> tuple[float, float]:
    """The per-axis median of `points` (at least one), the measurement `fresh_sightings` make.

    Taken standing at the approach point, this is where the object is in the map frame the
    localiser gives there and then, the frame the fine approach will drive in, so the
    localiser's error at that spot cancels; the trusted estimate mixes the errors of every
    pose it was seen from."""
    xs, ys = zip(*points, strict=True)
    return statistics.median(xs), statistics.median(ys)


def spread(points: Sequence[tuple[float, float]]) -> float:
    """The largest distance (m) between two of `points`; 0 for fewer than two."""
    return max((math.dist(a, b) for i, a in enumerate(points) for b in points[i + 1 :]), default=0.0)


def seen_from_positions(
    sightings: Iterable[Sighting],
    obj: TrustedObject,
    max_distance_m: float,
    unknown_colours: tuple[str, ...] = ("", "unknown"),
) -> list[tuple[float, float]]:
    """Where the base stood when the camera saw `obj` (its sightings, any time, within
    `max_distance_m` of its estimate), the newest first.

    Such a place is evidence, not geometry: the detector read the object from there. A ring
    whose hole faces a wall a few decimetres off is seen only far off its axis, from few
    places (gen_1036: the viewing point on its approach line, 64 deg off the axis, saw nothing,
    and the true ring was forgotten as moved)."""
    return [
        s.seen_from
        for s in reversed(list(sightings))
        if s.seen_from is not None
        and may_be(s, obj, -math.inf, unknown_colours)
        and math.hypot(s.x - obj.x, s.y - obj.y) <= max_distance_m
    ]
