"""The benchmarks' deadline: a hung run is killed with everything it started, and says why.

A benchmark mission or rostest run that hangs must not leave its roscore and
nodes behind (they would slow every later run of the table), and its failure
reason must keep the last line it wrote.
"""

import importlib.util
import sys
import textwrap
import time
from pathlib import Path

from support import REPO_ROOT

SPEC = importlib.util.spec_from_file_location("bench_launcher", REPO_ROOT / "bench" / "launcher.py")
launcher = importlib.util.module_from_spec(SPEC)
sys.modules["bench_launcher"] = launcher
SPEC.loader.exec_module(launcher)

HANGS_WITH_A_GRANDCHILD = textwrap.dedent(
    """
    import subprocess, sys, time
    grandchild = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"], start_new_session=True)
    print(grandchild.pid, flush=True)
    print("loading the world", file=sys.stderr, flush=True)
    print("waiting for the brain", file=sys.stderr, flush=True)
    time.sleep(120)
    """
)


def alive(pid: int) -> bool:
    """A process that exists and is not a zombie (a killed orphan may wait for a reaper)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_a_hung_run_is_killed_with_its_grandchildren_and_keeps_its_last_words():
    started = time.monotonic()
    done = launcher.run_with_deadline([sys.executable, "-c", HANGS_WITH_A_GRANDCHILD], timeout_s=3.0)
    took = time.monotonic() - started
    assert done.timed_out
    assert took < 20.0, f"the deadline of 3 s took {took:.1f} s (a grandchild kept the pipes open?)"
    assert done.last_words() == "waiting for the brain"
    assert done.killed_note() == " (killed after 3 wall s)"
    grandchild = int(done.stdout.split()[0])
    deadline = time.monotonic() + 5.0
    while alive(grandchild) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not alive(grandchild), "the hung run's grandchild (own session) still runs"


def test_a_run_that_ends_in_time_gives_its_exit_status_and_output():
    done = launcher.run_with_deadline(
        [sys.executable, "-c", 'import sys; print(\'{"state": "DONE"}\'); sys.exit(3)'], timeout_s=30.0
    )
    assert not done.timed_out
    assert done.returncode == 3
    assert done.stdout.strip() == '{"state": "DONE"}'
    assert done.last_words() == '{"state": "DONE"}'
    assert done.killed_note() == ""


def test_a_master_on_a_port_another_run_took_is_not_taken_for_its_own(tmp_path):
    """Two runs that drew the same free port: the second must not talk to the first one's master
    (they would share every topic); it starts its own on another port."""
    first = launcher.RosMaster(sim_time=False, log_dir=tmp_path / "first").start()
    second = launcher.RosMaster(sim_time=False, log_dir=tmp_path / "second")
    second._use_port(first.port)
    try:
        second.start(timeout_s=20.0)
        assert second.port != first.port and second.owns_master() and first.owns_master()
        assert second.master_pid() != first.master_pid()
    finally:
        second.stop()
        first.stop()
