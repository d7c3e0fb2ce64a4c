#!/usr/bin/env python3
"""Runs every test: the unit tests in one pytest process, then each integration
test file in a pytest process of its own (rospy allows one node per process),
each under a hard wall-clock limit. Prints one combined closing line.

A file may set its own limit with a line ``# harness-timeout: SECONDS``.

An integration file that fails is run once more when the whole run can afford
it (RERUN_BUDGET_S): the simulations run as fast as the CPU allows, so their
timing differs from run to run. Both outcomes are printed, the summary marks
the file FLAKY, and the closing line counts it: a flaky file is a defect to look
at, not a pass to forget. A file that fails twice fails the run.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_FILE_TIMEOUT_S = 600
RERUN_BUDGET_S = 2100  # no rerun that could end after this much wall time (CI allows 40 min)
TIMEOUT_RE = re.compile(r"^# harness-timeout:\s*(\d+)", re.MULTILINE)


def file_timeout(path: Path) -> int:
    match = TIMEOUT_RE.search(path.read_text())
    return int(match.group(1)) if match else DEFAULT_FILE_TIMEOUT_S


def run_pytest(targets: list[str], junit: Path, timeout_s: int, extra: list[str]) -> tuple[dict, float]:
    """One pytest process; returns its counts (from JUnit XML) and wall time."""
    argv = [sys.executable, "-m", "pytest", *targets, f"--junitxml={junit}", "-p", "no:cacheprovider", *extra]
    start = time.monotonic()
    try:
        rc = subprocess.run(argv, cwd=ROOT, timeout=timeout_s).returncode
    except subprocess.TimeoutExpired:
        print(f"[tests] HARD TIME-OUT after {timeout_s} s: {' '.join(targets)}", flush=True)
        return {"passed": 0, "failed": 1, "skipped": 0, "errors": 0}, time.monotonic() - start
    counts = {"passed": 0, "failed": 0, "skipped": 0, "errors": 0}
    if junit.exists():
        for suite in ET.parse(junit).getroot().iter("testsuite"):
            tests = int(suite.get("tests", 0))
            failed = int(suite.get("failures", 0))
            errors = int(suite.get("errors", 0))
            skipped = int(suite.get("skipped", 0))
            counts["failed"] += failed
            counts["errors"] += errors
            counts["skipped"] += skipped
            counts["passed"] += tests - failed - errors - skipped
    if rc not in (0, 5) and counts["failed"] + counts["errors"] == 0:
        counts["errors"] += 1  # pytest itself failed (collection error, crash)
    return counts, time.monotonic() - start


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--only", choices=["unit", "integration", "all"], default="all")
    parser.add_argument("-k", default=None, help="pytest -k expression")
    args, extra = parser.parse_known_args()
    if args.k:
        extra += ["-k", args.k]
    results_dir = ROOT / ".test-results"
    results_dir.mkdir(exist_ok=True)
    total = {"passed": 0, "failed": 0, "skipped": 0, "errors": 0}
    table = []
    jobs: list[tuple[str, list[str], int]] = []
    if args.only in ("unit", "all"):
        jobs.append(("unit", ["tests/unit"], 1800))
    if args.only in ("integration", "all"):
        for path in sorted((ROOT / "tests" / "integration").glob("test_*.py")):
            jobs.append((path.stem, [str(path.relative_to(ROOT))], file_timeout(path)))
    run_start = time.monotonic()
    flaky = []
    for name, targets, timeout_s in jobs:
        print(f"[tests] == {name} (limit {timeout_s} s)", flush=True)
        counts, wall = run_pytest(targets, results_dir / f"{name}.xml", timeout_s, extra)
        failed_first = counts["failed"] + counts["errors"]
        affordable = time.monotonic() - run_start + wall < RERUN_BUDGET_S
        if failed_first and name != "unit" and affordable:
            print(f"[tests] {name}: {failed_first} failed; running the file once more", flush=True)
            counts, wall_again = run_pytest(targets, results_dir / f"{name}.rerun.xml", timeout_s, extra)
            wall += wall_again
            if counts["failed"] + counts["errors"] == 0:
                flaky.append(name)
                print(f"[tests] {name}: FLAKY (failed {failed_first}, then passed)", flush=True)
        for key in total:
            total[key] += counts[key]
        table.append((name, counts, wall))
    print("\n[tests] summary")
    for name, counts, wall in table:
        print(
            f"  {name:40s} {counts['passed']:4d} passed {counts['failed'] + counts['errors']:3d} failed"
            f" {counts['skipped']:3d} skipped  {wall:6.1f} s{'  FLAKY: passed on its rerun' if name in flaky else ''}"
        )
    failed = total["failed"] + total["errors"]
    note = f", {len(flaky)} flaky ({', '.join(flaky)})" if flaky else ""
    print(f"{total['passed']} passed, {failed} failed, {total['skipped']} skipped{note}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
