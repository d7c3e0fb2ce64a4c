"""Two missions side by side through the Ray sweep runner (rostest erazem_tests sweep_smoke.test).

bench/sweep.py runs two whole missions in the small mission room (tests/worlds/mission_room.yaml,
simulator seeds 1 and 2, 320 x 240, as fast as the CPU allows) as two Ray tasks at once. They must
have run isolated: two different ROS masters (neither the rostest's own), each mission's monitor
saw one brain only (one pass through the story, one ring picked, one coin tossed), both DONE and
borne out by the simulator's events, a run folder and ROS logs each, and nothing left running.
"""

import json
import os
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

from support import REPO_ROOT

pytestmark = pytest.mark.integration

SWEEP_WALL_LIMIT_S = 780.0  # both missions and Ray's start (about 270 s on the loaded 2-core VM)


def processes_marked(marker: bytes) -> list[int]:
    """Live processes whose environment holds `marker`."""
    found = []
    for environ in Path("/proc").glob("[0-9]*/environ"):
        try:
            if marker in environ.read_bytes():
                found.append(int(environ.parent.name))
        except OSError:
            continue
    return [pid for pid in found if pid != os.getpid()]


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    folder = Path(os.environ.get("ROS_LOG_DIR") or tmp_path_factory.mktemp("sweep")) / "sweep_smoke"
    marker = f"ERAZEM_SWEEP_SMOKE={uuid.uuid4().hex}"
    argv = [
        sys.executable,
        str(REPO_ROOT / "bench" / "sweep.py"),
        "--worlds=tests/worlds/mission_room.yaml",
        "--seeds",
        "1",
        "2",
        "--parallel=2",
        "--camera=320x240",
        "--time-limit=400",
        "--wall-limit=600",
        f"--out={folder / 'sweep.json'}",
        f"--runs-dir={folder / 'runs'}",
    ]
    env = {**os.environ, "ERAZEM_SWEEP_SMOKE": marker.split("=", 1)[1]}
    started = time.monotonic()
    done = subprocess.run(
        argv, cwd=REPO_ROOT, env=env, capture_output=True, text=True, timeout=SWEEP_WALL_LIMIT_S
    )
    took = time.monotonic() - started
    print(f"sweep of two missions: {took:.0f} wall s\n{done.stdout[-3000:]}")
    deadline = time.monotonic() + 30.0
    while processes_marked(marker.encode()) and time.monotonic() < deadline:
        time.sleep(1.0)
    return done, json.loads((folder / "sweep.json").read_text()), processes_marked(marker.encode())


def test_both_missions_end_done_and_borne_out(sweep):
    done, table, _ = sweep
    rows = table["missions"]
    assert len(rows) == 2, done.stdout[-2000:] + done.stderr[-2000:]
    for row in rows:
        assert row["result"] == "DONE" and row["simulator"] == "", (
            f"{row['key']}: {row['result']}: {row['reason']}"
        )
    assert done.returncode == 0 and table["success_rate"] == 1.0
    assert (Path(table["missions"][0]["run_folder"]).parent.parent / "sweep.md").exists()


def test_they_ran_on_two_masters_of_their_own(sweep):
    _, table, _ = sweep
    masters = [row["master"] for row in table["missions"]]
    assert masters[0]["uri"] != masters[1]["uri"] and masters[0]["pid"] != masters[1]["pid"]
    rostest_master = os.environ.get("ROS_MASTER_URI", "").rstrip("/")
    assert rostest_master not in {m["uri"].rstrip("/") for m in masters}
    homes = [Path(m["ros_home"]) for m in masters]
    assert homes[0] != homes[1] and all((home / "roscore.log").exists() for home in homes)


def test_each_monitor_heard_one_brain_only(sweep):
    """Shared topics would show as both brains' states in each monitor (every state twice) and
    both missions' simulator events (two rings picked, two coins tossed)."""
    _, table, _ = sweep
    for row in table["missions"]:
        states = row["state_sequence"]
        assert states.count("FINDING_GARGAMEL") == 1 and states.count("DONE") == 1, f"{row['key']}: {states}"
        assert all(a != b for a, b in zip(states, states[1:])), (
            f"{row['key']}: a state twice in a row: {states}"
        )
        events = row["event_counts"]
        assert events.get("ring_picked") == 1 and events.get("coin_tossed") == 1, f"{row['key']}: {events}"


def test_nothing_is_left_running(sweep):
    _, _, leftovers = sweep
    assert not leftovers, f"processes of the sweep still running: {leftovers}"
