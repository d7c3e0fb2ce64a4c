"""The fault benchmark's table: rounds from several results files merge, ratios stay within a world.

The fault figures are merged from several rounds (a round of every fault
is about an hour on the project's 2-core VM), so `bench_faults.py --merge`
must neither count a mission twice nor compare a slow world's missions with a
fast world's fault-free run.
"""

import importlib.util
import json
import sys

import pytest

from support import REPO_ROOT

SPEC = importlib.util.spec_from_file_location("bench_faults", REPO_ROOT / "bench" / "bench_faults.py")
bench_faults = importlib.util.module_from_spec(SPEC)
sys.modules["bench_faults"] = bench_faults
SPEC.loader.exec_module(bench_faults)


def mission(fault: str, world: str, seed: int, sim_s: float, state: str = "DONE") -> dict:
    return {"fault": fault, "world": world, "seed": seed, "sim_s": sim_s, "state": state}


def write(path, runs: list[dict], complete: bool = True):
    path.write_text(json.dumps({"runs": runs, "complete": complete}))
    return path


def test_ratio_is_taken_within_each_world():
    runs = [
        mission("none", "small", 1, 100.0),
        mission("none", "big", 1, 400.0),
        mission("kidnap", "small", 1, 110.0),
        mission("kidnap", "small", 2, 130.0),
        mission("kidnap", "big", 1, 400.0),
    ]
    row = {r["fault"]: r for r in bench_faults.summarise(runs)}["kidnap"]
    assert row["vs_fault_free"] == pytest.approx((1.1 + 1.3 + 1.0) / 3, abs=0.01)
    assert row["median_vs_fault_free"] == pytest.approx(1.1, abs=0.01)
    assert row["done"] == 3 and row["runs"] == 3 and row["success"] == 1.0


def test_failures_name_world_seed_state_and_reason():
    runs = [
        mission("none", "w", 1, 100.0),
        mission("none", "w", 2, 900.0, "FAILED") | {"reason": "time limit"},
    ]
    row = bench_faults.summarise(runs)[0]
    assert row["success"] == 0.5 and row["mean_sim_s"] == 100.0
    assert row["failures"] == ["w/2: FAILED: time limit"]


def test_merge_keeps_chosen_faults_and_refuses_a_mission_twice(tmp_path):
    first = write(
        tmp_path / "a.json", [mission("none", "w", 1, 100.0), mission("all_at_once", "w", 1, 150.0)]
    )
    second = write(tmp_path / "b.json", [mission("none", "w", 2, 120.0)], complete=False)
    runs, complete = bench_faults.merged_runs([first, second], {"none"})
    assert [(r["fault"], r["seed"]) for r in runs] == [("none", 1), ("none", 2)]
    assert not complete
    with pytest.raises(ValueError, match="in both"):
        bench_faults.merged_runs([first, first], {"none"})


def test_a_mission_process_without_a_result_says_why():
    from launcher import DeadlinedRun  # bench/ is on sys.path once bench_faults is loaded

    hung = DeadlinedRun(None, "", "waiting", timed_out=True, timeout_s=1920.0)
    with pytest.raises(ValueError, match=r"hung \(killed after 1920 wall s\)"):
        bench_faults.mission_result(hung)
    silent = DeadlinedRun(1, "", "Traceback", timed_out=False, timeout_s=1920.0)
    with pytest.raises(ValueError, match=r"printed no result \(exit 1\)"):
        bench_faults.mission_result(silent)
    finished = DeadlinedRun(0, 'starting\n{"state": "DONE"}\n', "", timed_out=False, timeout_s=1920.0)
    assert bench_faults.mission_result(finished) == {"state": "DONE"}


def test_a_done_the_simulator_does_not_bear_out_is_a_failure_with_its_reason():
    runs = [
        mission("none", "small", 1, 100.0),
        {**mission("kidnap", "small", 1, 110.0), "simulator": ""},
        {**mission("kidnap", "small", 2, 120.0), "simulator": "no bride (woman_a (green)) got the ring"},
    ]
    row = {r["fault"]: r for r in bench_faults.summarise(runs)}["kidnap"]
    assert (row["runs"], row["done"], row["mean_sim_s"]) == (2, 1, 110.0)
    assert row["failures"] == ["small/2: DONE:  (the simulator: no bride (woman_a (green)) got the ring)"]
