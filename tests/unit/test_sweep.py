"""bench/sweep.py without missions: the grid's worlds, resuming, failed rows that say why, the report."""

import importlib.util
import json
import sys

import pytest

from erazem_world.generator import FEATURES, chosen_features
from support import REPO_ROOT

sys.path.insert(0, str(REPO_ROOT / "bench"))
SPEC = importlib.util.spec_from_file_location("bench_sweep", REPO_ROOT / "bench" / "sweep.py")
sweep = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(sweep)

import sweep_mission  # noqa: E402
from sweep_mission import Mission, MissionSettings, run_isolated_mission  # noqa: E402
from sweep_report import write_report  # noqa: E402


def test_a_number_of_worlds_is_the_default_world_and_that_many_fresh_seeds():
    assert sweep.expand_worlds(["3"]) == ["default", "gen:1021", "gen:1022", "gen:1023"]
    assert sweep.expand_worlds(["default", "gen:1021-1070"]) == sweep.expand_worlds(["50"])
    assert sweep.expand_worlds(["tests/worlds/mission_room.yaml", "gen:7"]) == [
        "tests/worlds/mission_room.yaml",
        "gen:7",
    ]
    assert min(sweep.FRESH_SEEDS) > 100  # no test, benchmark or development seed


def test_the_sweeps_seeds_draw_every_feature_deterministically_and_at_least_two_each():
    for seed in sweep.FRESH_SEEDS:
        drawn = chosen_features(seed, "draw")
        assert drawn == chosen_features(seed, "draw") and len(drawn) >= 2 and drawn <= set(FEATURES)
    every = set().union(*(chosen_features(s, "draw") for s in sweep.FRESH_SEEDS))
    assert every == set(FEATURES), f"the sweep's seeds never draw {set(FEATURES) - every}"


def test_every_mission_of_a_grid_has_its_own_key():
    grid = [
        Mission(w, f, s, c)
        for w in sweep.expand_worlds(["5", "tests/worlds/mission_room.yaml"])
        for f in ("none", "depth_noise_x3")
        for s in (1, 2)
        for c in ("640x480", "320x240")
    ]
    assert len({m.key for m in grid}) == len(grid) == 7 * 2 * 2 * 2


def test_faults_are_bench_faults_with_their_launch_arguments_or_drivers():
    faults = sweep.sweep_faults()
    assert faults["none"] == ((), False)
    assert faults["depth_noise_x3"] == ((("depth_noise_scale", "3.0"),), False)
    assert faults["kidnap"] == ((), True)  # an event fault: bench_faults.py --one runs its drivers
    # spoken answers, 30 % mumbled: launch arguments that replace run_final_task's own options
    assert faults["audio_mumbling_30"] == ((("speech", "audio"), ("mumble_probability", "0.3")), False)


def test_a_bench_faults_mission_gives_its_row_or_says_why_not():
    line = json.dumps(
        {"state": "DONE", "sim_s": 150.0, "reason": "she said yes", "simulator": "", "collisions": 0}
    )
    row = sweep_mission.fault_run_row(f"starting\n{line}\n", 0, "")
    assert row["result"] == "DONE" and row["sim_s"] == 150.0 and row["simulator"] == ""
    row = sweep_mission.fault_run_row("", 1, "roscore exited early")
    assert row["result"] == "no summary" and "roscore exited early" in row["reason"]


def test_a_stopped_sweep_resumes_with_the_missions_it_has_no_row_for(tmp_path):
    grid = [Mission("default", "none", seed, "320x240") for seed in (1, 2, 3)]
    out = tmp_path / "sweep.json"
    done = {"key": grid[0].key, "result": "DONE", "simulator": "", "sim_s": 300.0}
    failed = {"key": grid[1].key, "result": "hung", "reason": "killed after 10 wall s"}
    sweep.write_results(out, [done, failed], {"grid_size": 3})
    rows = sweep.load_table(out)["missions"]
    assert sweep.missions_to_run(grid, rows, retry_failed=False) == [grid[2]]
    assert sweep.missions_to_run(grid, rows, retry_failed=True) == grid[1:]
    table = json.loads(out.read_text())
    assert table["success_rate"] == 0.5 and table["failures"][0]["reason"] == "killed after 10 wall s"
    retried = sweep.merge_rows(
        rows, [{"key": grid[1].key, "result": "DONE", "simulator": "", "sim_s": 280.0}]
    )
    assert [r["key"] for r in retried] == [grid[0].key, grid[1].key]
    assert retried[1]["earlier_runs"][0]["result"] == "hung", "a retried mission keeps its failure"


def test_merging_sweeps_keeps_the_newest_row_per_mission_and_the_runs_it_replaced(tmp_path, capsys):
    def row(world: str, commit: str, result: str, sim_s: float) -> dict:
        key = f"{world.replace(':', '_')}__none__s1__640x480"
        return {
            "key": key,
            "world": world,
            "result": result,
            "simulator": "",
            "sim_s": sim_s,
            "commit": commit,
            "run_folder": f"/runs/{commit}/{key}",
            "wall_s": sim_s * 2,
        }

    meta = {"worlds": [], "faults": ["none"], "seeds": [1], "camera": ["640x480"]}
    out, fix = tmp_path / "sweep.json", tmp_path / "fix.json"
    first = [row("gen:1022", "aaa1111", "FAILED", 900.0), row("gen:1021", "aaa1111", "DONE", 300.0)]
    first.append(row("default", "aaa1111", "DONE", 250.0))
    sweep.write_results(
        out,
        first,
        {**meta, "worlds": ["default", "gen:1021", "gen:1022"], "commit_notes": {"aaa1111": "the first try"}},
    )
    measured_again = {
        **first[1],
        "localisation_error_m": {"mean": 0.01, "max": 0.03},
    }  # same run, from its bag
    sweep.write_results(
        fix,
        [
            row("gen:1022", "bbb2222", "DONE", 400.0),
            measured_again,
            row("gen:1023", "bbb2222", "DONE", 350.0),
        ],
        {**meta, "worlds": ["gen:1021", "gen:1022", "gen:1023"]},
    )
    assert sweep.merge_into(out, [fix], None) == 0
    table = json.loads(out.read_text())
    rows = {r["key"].split("__")[0]: r for r in table["missions"]}
    assert [r["key"].split("__")[0] for r in table["missions"]] == [
        "default",
        "gen_1021",
        "gen_1022",
        "gen_1023",
    ]
    assert rows["gen_1022"]["result"] == "DONE" and rows["gen_1022"]["earlier_runs"] == [
        {"commit": "aaa1111", "result": "FAILED", "sim_s": 900.0, "reason": None}
    ]
    assert "earlier_runs" not in rows["gen_1021"] and rows["gen_1021"]["localisation_error_m"]["mean"] == 0.01
    assert table["success_rate"] == 1.0 and table["grid_size"] == 4 and table["complete"]
    assert table["commit"] == (
        "aaa1111 (default, gen_1021: the first try), bbb2222 (gen_1022-1023; re-runs of gen_1022)"
    )
    assert (
        "- **gen_1022__none__s1__640x480**: bbb2222 DONE at 400.0 s; before: aaa1111 FAILED at 900.0 s"
        in (out.with_suffix(".md").read_text())
    )
    assert sweep.merge_into(out, [tmp_path / "missing.json"], None) == 2
    assert "no such sweep table" in capsys.readouterr().err and json.loads(out.read_text()) == table


def test_world_ranges_name_runs_of_consecutive_generated_seeds():
    from sweep_merge import world_ranges

    worlds = ["gen_1030", "gen_1021", "default", "gen_1022", "gen_1023", "tests/worlds/mission_room.yaml"]
    assert world_ranges(worlds) == "default, gen_1021-1023, gen_1030, tests/worlds/mission_room.yaml"


def test_a_world_that_cannot_be_loaded_is_a_failed_row_with_its_reason(tmp_path):
    mission = Mission(str(tmp_path / "no_such_world.yaml"), "none", 1, "320x240")
    row = run_isolated_mission(mission, MissionSettings(str(tmp_path), 10.0, 30.0, 0.0))
    assert row["result"] == "bad world" and "world file not found" in row["reason"]


def test_a_mission_that_hangs_is_killed_and_its_row_says_so(tmp_path, monkeypatch):
    monkeypatch.setattr(sweep_mission, "ROOT", tmp_path)  # its tools/run_final_task.py sleeps past the limit
    (tmp_path / "tools").mkdir()
    (tmp_path / "tools" / "run_final_task.py").write_text(
        "import sys, time\nprint('waiting for the brain', file=sys.stderr, flush=True)\ntime.sleep(60)\n"
    )
    mission = Mission("tests/worlds/mission_room.yaml", "none", 1, "320x240")
    row = run_isolated_mission(mission, MissionSettings(str(tmp_path / "runs"), 10.0, 2.0, 0.0))
    assert row["result"] == "hung" and "killed after 2 wall s" in row["reason"]
    assert "waiting for the brain" in row["reason"] and row["wall_s"] < 20.0


def test_a_ray_worker_that_dies_is_a_failed_row_not_a_success(tmp_path):
    ray = pytest.importorskip("ray")
    ray.init(
        address="local",
        num_cpus=1,
        include_dashboard=False,
        log_to_driver=False,
        object_store_memory=80 * 1024**2,
    )
    try:

        @ray.remote(max_retries=0)
        def dies() -> dict:
            import os

            os._exit(1)

        row = sweep.collect(dies.remote(), Mission("default", "none", 1, "320x240"), tmp_path / "sweep.json")
    finally:
        ray.shutdown()
    assert row["result"] == "worker lost" and "Worker" in row["reason"]


def test_a_local_sweep_whose_ray_died_stops_without_failed_rows(tmp_path, monkeypatch):
    ray = pytest.importorskip("ray")

    def raylet_gone(ref):
        raise ray.exceptions.LocalRayletDiedError()

    monkeypatch.setattr(ray, "get", raylet_gone)
    mission = Mission("default", "none", 1, "320x240")
    with pytest.raises(sweep.LocalRayGoneError, match="LocalRayletDiedError"):
        sweep.collect(object(), mission, tmp_path / "sweep.json", local=True)
    row = sweep.collect(object(), mission, tmp_path / "sweep.json", local=False)  # a cluster's node
    assert row["result"] == "worker lost" and "LocalRayletDiedError" in row["reason"]


def test_an_interrupted_local_sweep_kills_its_missions_processes_by_their_ros_home(tmp_path):
    import subprocess

    runs = tmp_path / "runs"
    mine = Mission("default", "none", 1, "320x240")
    other = Mission("default", "none", 2, "320x240")
    started = []
    for mission in (mine, other):  # each in its own session, as roslaunch starts nodes
        env = {"PATH": "/usr/bin:/bin", "ROS_HOME": str(runs / mission.key / "ros_home")}
        started.append(subprocess.Popen(["sleep", "60"], env=env, start_new_session=True))
    try:
        assert sweep.stop_local_missions(runs, [mine]) == 1
        assert started[0].wait(timeout=5.0) == -9 and started[1].poll() is None
    finally:
        for process in started:
            process.kill()
            process.wait()


def test_the_report_has_the_success_table_features_and_failures(tmp_path):
    rows = [
        {
            "key": "gen_1000__none__s1__320x240",
            "world": "gen:1000",
            "fault": "none",
            "camera": "320x240",
            "result": "DONE",
            "simulator": "",
            "sim_s": 310.0,
            "world_features": ["crowd"],
            "time_per_state_s": {"FINDING_WOMAN": 100.0},
            "localisation_error_m": {"mean": 0.02, "max": 0.06},
            "questions": {"asked": 5, "reasked": 1, "manual": 0},
        },
        {
            "key": "gen_1001__none__s1__320x240",
            "world": "gen:1001",
            "fault": "none",
            "camera": "320x240",
            "result": "FAILED",
            "reason": "no safe place to toss a coin",
            "sim_s": 400.0,
            "world_features": ["crowd", "wells_near_walls"],
            "run_folder": "/runs/x",
            "questions": {"asked": 4, "reasked": 2, "manual": 1},
            "misheard": ["woman_a's favourite colour taken as black; she likes green"],
        },
    ]
    report = tmp_path / "sweep.md"
    write_report({"missions": rows, "grid_size": 2, "complete": True}, report, tmp_path / "sweep")
    text = report.read_text()
    assert "| 2 | 1/2 (50 %) | 310.0 |" in text and "| 0 | 1 | 9 / 3 / 1 |" in text
    assert "- **gen_1001__none__s1__320x240**: woman_a's favourite colour taken as black" in text
    assert "| crowd | 2 | 1/2 (50 %) |" in text and "| wells_near_walls | 1 | 0/1 (0 %) |" in text
    assert "no safe place to toss a coin" in text and "/runs/x" in text
    assert (tmp_path / "sweep" / "mission_times.png").stat().st_size > 1000
    assert (tmp_path / "sweep" / "time_per_state.png").exists()


def test_a_trusted_object_with_no_true_one_near_is_counted_false():
    from sweep_mission import trusted_objects_check

    from erazem_world import load_world

    world = load_world(REPO_ROOT / "tests" / "worlds" / "mission_room.yaml")
    trusted = [
        {"type": "face", "label": "woman_a", "x": -1.0, "y": 1.9},  # 4 cm from her picture
        {"type": "ring", "colour": "green", "x": 1.0, "y": -1.85},
        {"type": "ring", "colour": "red", "x": 1.0, "y": -1.85},  # no red ring in the room
        {"type": "face", "label": "gargamel", "x": -1.0, "y": 1.94},  # where woman_a hangs
        {"type": "ring", "colour": "unknown", "x": 1.02, "y": -1.85},  # the green ring, colour unread
        {"type": "ring", "colour": "unknown", "x": 0.0, "y": 0.0},  # no ring there at all
    ]
    check = trusted_objects_check(trusted, world)
    assert check["trusted_objects"] == 6
    assert check["false_trusted"] == [
        "ring red at (1.00, -1.85)",
        "face gargamel at (-1.00, 1.94)",
        "ring unknown at (0.00, 0.00)",
    ]
    assert check["unlabelled_trusted"] == ["ring unknown at (1.02, -1.85)"]
    assert check["trusted_error_max_m"] == pytest.approx(0.04, abs=0.005)


def test_a_missions_row_says_how_long_the_robot_took_to_start_and_each_state_lasted():
    from sweep_mission import mission_row

    from erazem_world import load_world

    world = load_world(REPO_ROOT / "tests" / "worlds" / "mission_room.yaml")
    states = [[2.1, "FINDING_GARGAMEL"], [30.0, "APPROACHING_GARGAMEL"], [40.5, "FAILED"]]
    summary = {"result": "FAILED", "why": "time limit", "states": states, "sim_duration_s": 41.0}
    row = mission_row(summary, world)
    assert row["brain_start_s"] == 2.1 and row["last_state"] == "APPROACHING_GARGAMEL"
    assert row["time_per_state_s"] == {"FINDING_GARGAMEL": pytest.approx(27.9), "APPROACHING_GARGAMEL": 10.5}
