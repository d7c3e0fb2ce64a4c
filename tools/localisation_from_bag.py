#!/usr/bin/env python3
"""The localiser's error over a run, measured again from its bag (`run.bag` of a run folder).

The same measure as a run's summary (tools/run_final_task.localisation_errors: each
/amcl_pose against /sim/ground_truth interpolated to its stamp), for runs whose summary was
written before that measure used every truth sample. Prints one line per bag; `--json`
prints the summary's `localisation_error_m` field instead.

    python3 tools/localisation_from_bag.py runs/*/run.bag
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import rosbag

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run_final_task import localisation_errors, localisation_figures  # noqa: E402  (tools/ is on the path only now)


def error_figures(bag_path: Path) -> dict:
    """The localiser's error over the bag, as a run's summary gives it (m)."""
    truth, estimate = [], []
    with rosbag.Bag(str(bag_path)) as bag:
        for topic, msg, _ in bag.read_messages(topics=["/sim/ground_truth", "/amcl_pose"]):
            p = msg.pose.pose.position
            (truth if topic == "/sim/ground_truth" else estimate).append(
                (msg.header.stamp.to_sec(), p.x, p.y)
            )
    errors = localisation_errors(truth, estimate)
    if not errors:
        raise ValueError(f"{bag_path}: no /amcl_pose or no /sim/ground_truth to compare")
    return localisation_figures(errors)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bags", type=Path, nargs="+")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON, one line per bag")
    args = parser.parse_args()
    failed = 0
    for bag_path in args.bags:
        try:
            figures = error_figures(bag_path)
        except (OSError, ValueError, rosbag.ROSBagException) as exc:
            print(f"{bag_path}: {exc}", file=sys.stderr)
            failed += 1
            continue
        if args.json:
            print(json.dumps({"bag": str(bag_path), "localisation_error_m": figures}))
        else:
            print(
                f"{bag_path}: mean {100 * figures['mean']:.1f} cm, max {100 * figures['max']:.1f} cm"
                f" over {figures['samples']} poses"
            )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
