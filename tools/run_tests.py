#!/usr/bin/env python3
"""Runs every test: the unit tests in one pytest run (on every core), then every registered
rostest file (``add_rostest`` in catkin_ws/src/*/CMakeLists.txt, the list that
``catkin_make run_tests`` runs), each through ``rostest`` with its own master.

rostest starts the nodes from the project's launch files, runs the test node (one
pytest file of tests/integration) under its ``time-limit``, and tears everything
down. This runner adds what a person running ``make test`` wants on top:

- one summary line per file and a combined closing line;
- for a failing file, pytest's report and the log lines of every node that died;
- a check after every file that no process it started is still running (each
  carries the file's ROS_LOG_DIR; a leftover is killed and counted as a failure);
- one rerun of a failing integration file when the whole run can afford it
  (RERUN_BUDGET_S): the simulations run as fast as the CPU allows, so their timing
  differs from run to run. The summary marks such a file FLAKY and the closing line
  counts it: a flaky file is a defect to look at, not a pass to forget.

Each rostest run writes under .test-results/: ``<name>.rostest.log`` (rostest's own
output, nodes with output="screen" included), ``ros-log/<name>/`` (ROS_LOG_DIR: every
node's log) and ``rostest/`` (the JUnit XML files).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / ".test-results"
RERUN_BUDGET_S = 2100  # no rerun that could end after this much wall time (CI allows 40 min)
TEARDOWN_MARGIN_S = 120  # rostest's own start and teardown on top of the test's time-limit
ADD_ROSTEST_RE = re.compile(r"^\s*add_rostest\(\s*(\S+)((?:\s+ARGS(?:\s+[^\s)]+)+)?)\s*\)", re.MULTILINE)
TIME_LIMIT_RE = re.compile(r'time-limit="([\d.]+)"')
TEST_NAME_RE = re.compile(r'test-name="([^"]+)"')
DIED_RE = re.compile(r"\[([\w-]+)-\d+\] process has died \[pid \d+, exit code (-?\d+)")


@dataclass
class Rostest:
    """One registered rostest: a package's .test file and its launch arguments."""

    package: str
    path: Path
    args: list[str]

    @property
    def name(self) -> str:
        suffix = "".join(f"__{arg.replace(':=', '_')}" for arg in self.args)
        return f"{self.path.stem}{suffix}"

    @property
    def test_names(self) -> list[str]:
        return TEST_NAME_RE.findall(self.path.read_text())

    @property
    def time_limit_s(self) -> float:
        limits = [float(v) for v in TIME_LIMIT_RE.findall(self.path.read_text())]
        return sum(limits) if limits else 60.0  # rostest's default time-limit per test


def registered_rostests() -> list[Rostest]:
    """Every ``add_rostest(file [ARGS ...])`` of every package, in package then file order."""
    found = []
    for cmake in sorted((ROOT / "catkin_ws" / "src").glob("*/CMakeLists.txt")):
        package = re.search(r"project\((\w+)\)", cmake.read_text()).group(1)
        for match in ADD_ROSTEST_RE.finditer(cmake.read_text()):
            args = match.group(2).split()[1:] if match.group(2) else []
            found.append(Rostest(package, cmake.parent / match.group(1), args))
    return found


def junit_counts(paths: list[Path]) -> dict:
    counts = {"passed": 0, "failed": 0, "skipped": 0, "errors": 0}
    for junit in paths:
        if not junit.exists():
            continue
        for suite in ET.parse(junit).getroot().iter("testsuite"):
            tests = int(suite.get("tests", 0))
            failed, errors = int(suite.get("failures", 0)), int(suite.get("errors", 0))
            skipped = int(suite.get("skipped", 0))
            counts["failed"] += failed
            counts["errors"] += errors
            counts["skipped"] += skipped
            counts["passed"] += tests - failed - errors - skipped
    return counts


def xdist_installed() -> bool:
    """pytest-xdist is in requirements.txt; a venv made before it came runs the tests in one process."""
    if importlib.util.find_spec("xdist") is None:
        print("[tests] pytest-xdist not installed (make setup installs it): one process", flush=True)
        return False
    return True


def run_unit(extra: list[str], workers: str) -> tuple[dict, float]:
    """The unit tests in one pytest run, spread over `workers` processes (pytest-xdist; "1":
    one process, for --pdb or -x), the JUnit XML under .test-results/."""
    junit = RESULTS / "unit.xml"
    junit.unlink(missing_ok=True)
    argv = [
        sys.executable,
        "-m",
        "pytest",
        "tests/unit",
        f"--junitxml={junit}",
        "-p",
        "no:cacheprovider",
        *([] if workers == "1" or "-n" in extra or not xdist_installed() else ["-n", workers]),
        *extra,
    ]
    start = time.monotonic()
    try:
        rc = subprocess.run(argv, cwd=ROOT, timeout=1800).returncode
    except subprocess.TimeoutExpired:
        print("[tests] HARD TIME-OUT after 1800 s: tests/unit", flush=True)
        return {"passed": 0, "failed": 1, "skipped": 0, "errors": 0}, time.monotonic() - start
    counts = junit_counts([junit])
    if rc not in (0, 5) and counts["failed"] + counts["errors"] == 0:
        counts["errors"] += 1  # pytest itself failed (collection error, crash)
    return counts, time.monotonic() - start


def processes_of_run(log_dir: Path) -> list[tuple[int, str]]:
    """Every live process started for one rostest run: all inherit its ROS_LOG_DIR."""
    marker = f"ROS_LOG_DIR={log_dir}".encode()
    found = []
    for proc in Path("/proc").glob("[0-9]*"):
        try:
            if int(proc.name) == os.getpid() or marker not in (proc / "environ").read_bytes().split(b"\0"):
                continue
            cmdline = (proc / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        found.append((int(proc.name), cmdline.strip()))
    return found


def kill_leftovers(test_name: str, log_dir: Path) -> int:
    """Kill and report what a rostest run left running; the number of processes left."""
    time.sleep(1.0)  # a node interrupted at teardown may still be on its way out
    left = processes_of_run(log_dir)
    for pid, cmdline in left:
        print(f"[tests] {test_name}: LEFT RUNNING after rostest: pid {pid}: {cmdline[:200]}", flush=True)
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    return len(left)


def tail(path: Path, lines: int) -> str:
    if not path.exists():
        return f"  ({path} does not exist)"
    return "\n".join("  " + line for line in path.read_text(errors="replace").splitlines()[-lines:])


def report_failure(test: Rostest, log_dir: Path, rostest_log: Path) -> None:
    """pytest's report, then the last lines of every node that died during the run."""
    runs = [d for d in log_dir.iterdir() if d.is_dir() and d.name != "latest"] if log_dir.exists() else []
    for name in test.test_names:
        for stdout in sorted(p for run in runs for p in run.glob(f"{name}-*-stdout.log")):
            print(f"[tests] {test.name}: test node {name} ({stdout}):\n{tail(stdout, 80)}", flush=True)
    launcher_logs = sorted(log_dir.glob("rostest-*.log")) if log_dir.exists() else []
    died = {found for path in launcher_logs for found in DIED_RE.findall(path.read_text(errors="replace"))}
    text = rostest_log.read_text(errors="replace") if rostest_log.exists() else ""
    for node, code in sorted(died):
        if node in test.test_names:
            continue
        logs = sorted(p for run in runs for p in run.glob(f"{node}-*.log"))
        print(f"[tests] {test.name}: node {node} died (exit code {code}); its log:", flush=True)
        for path in logs:
            print(tail(path, 25), flush=True)
        if not logs:  # output="screen": its lines are in rostest's output
            print("\n".join("  " + line for line in text.splitlines() if node in line)[-4000:], flush=True)
    print(f"[tests] {test.name}: rostest output: {rostest_log}; node logs: {log_dir}", flush=True)


def stop_group(proc: subprocess.Popen) -> None:
    """SIGINT to rostest's process group (its nodes shut down), SIGKILL after 30 s."""
    os.killpg(proc.pid, signal.SIGINT)
    try:
        proc.wait(30)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def _terminated(signum: int, frame) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def run_rostest(test: Rostest, attempt: str) -> tuple[dict, float]:
    """``rostest <package> <file> ARGS`` under a hard wall-clock limit; counts and wall time."""
    log_dir = RESULTS / "ros-log" / f"{test.name}{attempt}"
    shutil.rmtree(log_dir, ignore_errors=True)
    results_dir = RESULTS / "rostest"
    rostest_log = RESULTS / f"{test.name}{attempt}.rostest.log"
    argv = ["rostest", "--results-base-dir", str(results_dir), test.package, test.path.name, *test.args]
    junits = [results_dir / test.package / f"rosunit-{name}.xml" for name in test.test_names]
    for junit in junits:
        junit.unlink(missing_ok=True)
    env = dict(os.environ, ROS_LOG_DIR=str(log_dir), PYTHONUNBUFFERED="1")
    limit_s = test.time_limit_s + TEARDOWN_MARGIN_S
    start = time.monotonic()
    timed_out = False
    with open(rostest_log, "wb") as out:
        proc = subprocess.Popen(
            argv, cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True
        )
        try:
            rc = proc.wait(limit_s)
        except subprocess.TimeoutExpired:
            timed_out, rc = True, -1
            print(f"[tests] HARD TIME-OUT after {limit_s:.0f} s: {test.name}", flush=True)
            stop_group(proc)
        except BaseException:  # Ctrl-C, or SIGTERM (main makes it a KeyboardInterrupt): rostest goes too
            stop_group(proc)
            raise
    wall = time.monotonic() - start
    counts = junit_counts(junits)
    if (rc != 0 or timed_out) and counts["failed"] + counts["errors"] == 0:
        counts["errors"] += 1  # the test node timed out, crashed, or a fixture node failed to launch
    left = kill_leftovers(test.name, log_dir)
    if left:
        counts["errors"] += 1
    if counts["failed"] + counts["errors"]:
        report_failure(test, log_dir, rostest_log)
    return counts, wall


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--only", choices=["unit", "integration", "all"], default="all")
    parser.add_argument("--rostest", default="", help="run only the rostest files whose name contains this")
    parser.add_argument(
        "--unit-workers",
        default="auto",
        help="pytest-xdist processes for the unit tests: a number, 'auto' (one per core) or 1 (no xdist)",
    )
    args, extra = parser.parse_known_args()
    signal.signal(signal.SIGTERM, _terminated)
    RESULTS.mkdir(exist_ok=True)
    total = {"passed": 0, "failed": 0, "skipped": 0, "errors": 0}
    table, flaky = [], []
    run_start = time.monotonic()
    if args.only in ("unit", "all"):
        print("[tests] == unit (pytest tests/unit)", flush=True)
        counts, wall = run_unit(extra, args.unit_workers)
        table.append(("unit", counts, wall))
    tests = [t for t in registered_rostests() if args.rostest in t.name] if args.only != "unit" else []
    for test in tests:
        print(
            f"[tests] == rostest {test.package} {test.path.name} {' '.join(test.args)}"
            f" (time-limit {test.time_limit_s:.0f} s)",
            flush=True,
        )
        counts, wall = run_rostest(test, "")
        failed_first = counts["failed"] + counts["errors"]
        if failed_first and time.monotonic() - run_start + wall < RERUN_BUDGET_S:
            print(f"[tests] {test.name}: {failed_first} failed; running the file once more", flush=True)
            counts, wall_again = run_rostest(test, ".rerun")
            wall += wall_again
            if counts["failed"] + counts["errors"] == 0:
                flaky.append(test.name)
                print(f"[tests] {test.name}: FLAKY (failed {failed_first}, then passed)", flush=True)
        verdict = "ok" if counts["failed"] + counts["errors"] == 0 else "FAILED"
        print(f"[tests] {test.name}: {verdict}, {counts['passed']} passed in {wall:.1f} s", flush=True)
        table.append((test.name, counts, wall))
    for _, counts, _ in table:
        for key in total:
            total[key] += counts[key]
    print("\n[tests] summary")
    for name, counts, wall in table:
        print(
            f"  {name:58s} {counts['passed']:4d} passed {counts['failed'] + counts['errors']:3d} failed"
            f" {counts['skipped']:3d} skipped  {wall:6.1f} s{'  FLAKY: passed on its rerun' if name in flaky else ''}"
        )
    failed = total["failed"] + total["errors"]
    note = f", {len(flaky)} flaky ({', '.join(flaky)})" if flaky else ""
    print(
        f"{total['passed']} passed, {failed} failed, {total['skipped']} skipped{note}"
        f" ({len(tests)} rostest files; one alone: rostest <package> <file>.test)"
    )
    return 1 if failed else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt as exc:
        print(
            f"[tests] interrupted ({exc or 'Ctrl-C'}): the running rostest and its nodes were stopped",
            flush=True,
        )
        sys.exit(130)
