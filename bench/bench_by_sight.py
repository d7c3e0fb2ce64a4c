#!/usr/bin/env python3
"""The last centimetres by sight, from missions already run: is the fresh place better?

Before the arm, the brain measures a well or ring again from its approach point (or its
viewing point) and logs "measured again from here: (x, y) ... trusted (tx, ty)", or that it saw
it too few times ("seen N times from here"); a ring seen too few times there is measured at its
viewing point ("measuring the ... from its viewing point" comes first: that look is the
attempt's). For every such attempt in the given run folders (a sweep's or
bench_manipulation's: each holds the world file, `run.bag` and ROS logs), this
compares both places with the truth (benchmarks may read the world file) as the arm meets
them: the robot places the object relative to itself, so the localiser's error 5 s later (at
the arm, /amcl_pose against /sim/ground_truth) is taken out. Prints one line per measurement,
the mean error of the fresh and of the trusted place per kind, and how many arm attempts were
measured at all.

    python3 bench/bench_by_sight.py                       # the sweeps' run folders, runs/sweep-*/*/
    python3 bench/bench_by_sight.py /tmp/erazem-manipulation-*/*/
"""

from __future__ import annotations

import argparse
import bisect
import json
import math
import re
import statistics
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
ARM_DELAY_S = 5.0  # sim s from the measurement to the arm (the fine approach)
# the brain's by-sight lines, in rosout.log (sim time first) and in its own log (no sim time)
MEASURED = re.compile(
    r"^(?:(?P<t>\d+\.\d+) )?.*?brain: (?P<kind>ring|cylinder) (?P<colour>\w+) \S+ measured again from here: "
    r"\((?P<x>[-\d.]+), (?P<y>[-\d.]+)\).*trusted \((?P<tx>[-\d.]+), (?P<ty>[-\d.]+)\)"
)
VIEW = re.compile(r"^.*?brain: measuring the .* from its viewing point")
NOT_SEEN = re.compile(
    r"^(?:(?P<t>\d+\.\d+) )?.*?brain: (?P<kind>ring|cylinder) (?P<colour>\w+) \S+: seen \d+ times from here"
)


def attempts(lines: list[str]) -> list[tuple[str, re.Match]]:
    """Per arm attempt, in order: "measured" (from the approach point), "measured at its view"
    (too few sightings there, then measured at its viewing point) or "not seen" (the trusted
    estimate stood), with the brain's line that says so."""
    found: list[tuple[str, re.Match]] = []
    at_view = False
    for line in lines:
        if VIEW.match(line):
            at_view = True  # the last "not seen" was this attempt's first look; its view's follows
            continue
        if m := MEASURED.match(line):
            result = "measured at its view" if at_view else "measured"
        elif m := NOT_SEEN.match(line):
            result = "not seen"
        else:
            continue
        if at_view and found:
            found[-1] = (result, m)
        else:
            found.append((result, m))
        at_view = False
    return found


def pose_series(bag, topic: str) -> list[tuple[float, float, float]]:
    """(stamp, x, y) of every pose message on `topic`."""
    return [
        (t.to_sec(), msg.pose.pose.position.x, msg.pose.pose.position.y)
        for _, msg, t in bag.read_messages(topics=[topic])
    ]


def at(series: list[tuple[float, float, float]], stamp: float) -> tuple[float, float]:
    """The latest (x, y) of `series` at `stamp`."""
    i = min(len(series) - 1, max(0, bisect.bisect([s[0] for s in series], stamp) - 1))
    return series[i][1], series[i][2]


def arm_error(
    place: tuple[float, float], localiser_off: tuple[float, float], truth: tuple[float, float]
) -> float:
    """Metres between where the robot places an object relative to itself and where it is: the
    estimate less the localiser's offset (estimate - true pose), against the true object."""
    return math.hypot(place[0] - localiser_off[0] - truth[0], place[1] - localiser_off[1] - truth[1])


def world_file(folder: Path) -> Path | None:
    """The run's world: a generated one is written into its folder; a named one (the default
    world) is the one of this checkout that its summary.json names."""
    written = next(folder.glob("*.yaml"), None)
    if written is not None:
        return written
    summary = next(folder.rglob("summary.json"), None)
    if summary is None:
        return None
    named = ROOT / "worlds" / Path(json.loads(summary.read_text())["world"]).name
    return named if named.exists() else None


def measurements(folder: Path) -> list[dict]:
    """Every by-sight line of one run folder; with a bag, the arm-relevant error of both places."""
    rosout, world_path = next(folder.rglob("rosout.log"), None), world_file(folder)
    if rosout is None or world_path is None:
        return []
    world = yaml.safe_load(world_path.read_text())
    truth = {("ring", r["colour"]): (r["x"], r["y"]) for r in world.get("rings", [])}
    truth |= {("cylinder", c["colour"]): (c["x"], c["y"]) for c in world.get("cylinders", [])}
    estimate = true_pose = None
    if (bag_path := next(folder.rglob("run.bag"), None)) is not None:
        import rosbag

        with rosbag.Bag(str(bag_path)) as bag:
            estimate, true_pose = pose_series(bag, "/amcl_pose"), pose_series(bag, "/sim/ground_truth")
    found = []
    for result, m in attempts(rosout.read_text(errors="replace").splitlines()):
        row = {"run": folder.name, "kind": m["kind"], "measured": result != "not seen"}
        if result != "not seen" and estimate and true_pose:
            arm_t = float(m["t"]) + ARM_DELAY_S
            (ex, ey), (gx, gy) = at(estimate, arm_t), at(true_pose, arm_t)
            off, where = (ex - gx, ey - gy), truth[(m["kind"], m["colour"])]
            row["fresh_m"] = arm_error((float(m["x"]), float(m["y"])), off, where)
            row["trusted_m"] = arm_error((float(m["tx"]), float(m["ty"])), off, where)
        found.append(row)
    return found


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "folders", nargs="*", type=Path, help="run folders (a mission's; default the sweeps' runs/sweep-*/*/)"
    )
    folders = parser.parse_args().folders or sorted(ROOT.glob("runs/sweep-*/*/"))
    if not folders:
        print("no run folders: give some, or run a sweep first (bench/sweep.py)")
        return 0
    rows = [row for folder in folders for row in measurements(folder)]
    for row in rows:
        if "fresh_m" in row:
            print(
                f"{row['run']:32} {row['kind']:8} fresh {100 * row['fresh_m']:4.1f} cm,"
                f" trusted {100 * row['trusted_m']:4.1f} cm"
            )
    for kind in ("cylinder", "ring"):
        of_kind = [r for r in rows if r["kind"] == kind]
        measured = [r for r in of_kind if r["measured"]]
        scored = [r for r in measured if "fresh_m" in r]
        line = f"{kind}: measured by sight {len(measured)} of {len(of_kind)} arm attempts"
        if scored:
            line += (
                f"; mean error of {len(scored)} (with a bag): fresh"
                f" {100 * statistics.fmean(r['fresh_m'] for r in scored):.1f} cm,"
                f" trusted {100 * statistics.fmean(r['trusted_m'] for r in scored):.1f} cm"
            )
        print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
