#!/usr/bin/env python3
"""Fault benchmark: whole missions under one fault each, against fault-free ones.

For every fault, N missions (final_task.launch, brain included, as fast as the
CPU allows, 320 x 240) per world; each mission runs in its own process with a
private roscore and run folder (`--one`). Sensor faults are launch arguments of
the simulator; event faults are injected when the brain enters a state
(tests/fault_drivers.py, the same drivers the integration tests use): a 1 m
kidnap, the woman's well or ring moved after it was trusted, her ring nudged 25 cm
along its wall as the robot comes to pick it, a cube dropped ahead of the driving
robot, SIGKILLed nodes that roslaunch respawns; the maps given to the robot shifted 5 cm and
turned 1 deg against the world (`map_shifted`). Per fault: success rate, mean sim
time against the fault-free runs, node crashes (deaths roslaunch logged that the
benchmark did not cause), time-outs the brain or the
controller reported, and the state and reason of every failure. Writes
bench/results/faults.json and prints a table; `make report` (bench/report.py)
builds the README's and docs/results.md's fault figures from it.

    python3 bench/bench_faults.py                                  # every fault, N = 5, both worlds
    python3 bench/bench_faults.py --faults none kidnap --runs 2 --worlds tests/worlds/mission_room.yaml
    python3 bench/bench_faults.py --worlds default --first-seed 2 --runs 2 --out bench/results/b.json
    python3 bench/bench_faults.py --merge bench/results/a.json bench/results/b.json --out bench/results/ab.json
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "bench"), str(ROOT / "tests")]

from mission_truth import simulator_verdict  # noqa: E402 - bench/ is on the path only now

RESULTS = ROOT / "bench" / "results" / "faults.json"
WORLDS = ["tests/worlds/mission_room.yaml", "default"]
TIME_LIMIT_S = 900.0  # sim s the brain gets per mission
WALL_LIMIT_S = 1800.0  # wall s one mission may take before the benchmark stops it
MISSION_PROCESS_LIMIT_S = WALL_LIMIT_S + 120.0  # wall s before a hung `--one` process is killed, tree and all
DIED_RE = re.compile(r"\[([\w-]+?)-\d+\] process has died \[pid (\d+), exit code (-?\d+)")
TIMEOUT_RE = re.compile(r"took longer than its time-out|timed out after")
SEARCH_STATES = ("FINDING_WOMAN",)


@dataclass(frozen=True)
class Fault:
    """One fault: launch arguments of final_task.launch and/or drivers made per mission."""

    name: str
    launch: dict = field(default_factory=dict)
    drivers: str = ""  # a key of make_drivers
    in_default: bool = True  # run when no --faults are named (False: only by name, as in a sweep)


FAULTS = [
    Fault("none"),
    Fault("depth_noise_x3", {"depth_noise_scale": 3.0}),
    Fault("frames_lost_10", {"frame_drop_probability": 0.1}),
    Fault("frames_lost_30", {"frame_drop_probability": 0.3}),
    Fault("depth_offset_100ms", {"depth_stamp_offset": 0.1}),
    Fault("odometry_drift_x3", {"odometry_drift_scale": 3.0}),
    Fault("mumbling_50", {"mumble_probability": 0.5}),
    Fault("kidnap", drivers="kidnap"),
    Fault("well_moved", drivers="well_moved"),
    Fault("ring_moved", drivers="ring_moved"),
    Fault("ring_nudged", drivers="ring_nudged"),  # 25 cm along its wall as the robot comes to pick it
    Fault("cube_on_path", drivers="cube_on_path"),
    Fault("nodes_killed", drivers="nodes_killed"),
    Fault("map_shifted", {"map_shift_x": 0.04, "map_shift_y": 0.03, "map_turn_deg": 1.0}),  # 5 cm, 1 deg
    Fault(  # mission_faults.test's mix: every sensor and person fault at once, and a kidnap
        "all_at_once",
        {
            "depth_noise_scale": 3.0,
            "frame_drop_probability": 0.3,
            "depth_stamp_offset": 0.1,
            "odometry_drift_scale": 3.0,
            "mumble_probability": 0.5,
        },
        drivers="kidnap",
    ),
    # issue 39's audio missions: people speak (espeak-ng at 20 dB over room noise), the robot's
    # listener recognises them, 30 % of answers mumbled; by name only (bench/sweep.py --faults)
    Fault("audio_mumbling_30", {"speech": "audio", "mumble_probability": 0.3}, in_default=False),
]
RING_NUDGE_M = 0.25  # ring_nudged: four times the hook's reach (6 cm)
KIDNAP_TURN_PER_SEED = 3 * math.pi / 8  # each seed's kidnap first tries another direction


def of_the_brides_colour(objects, world):
    """The well or ring among `objects` of the favourite colour of the woman who will marry
    Gargamel: the mission needs it, so the event faults move it."""
    bride = next(p for p in world.women if p.will_marry and p.id in world.gargamel.likes)
    return next(o for o in objects if o.colour == bride.favourite_colour)


def make_drivers(kind: str, world, seed: int) -> list:
    """The drivers of one event fault for `world` and `seed` (tests/fault_drivers.py)."""
    from fault_drivers import (
        DropCubeAhead,
        Kidnap,
        KillNode,
        MoveDuringTask,
        MoveTrusted,
        free_place_near,
        wall_place_near,
    )

    if kind == "kidnap":
        return [Kidnap(world, SEARCH_STATES, first_angle=(seed - 1) * KIDNAP_TURN_PER_SEED)]
    if kind == "well_moved":
        well = of_the_brides_colour(world.cylinders, world)
        place = free_place_near(world, well.x, well.y, 2.0) or free_place_near(world, well.x, well.y, 1.0)
        return [
            MoveTrusted(
                "cylinder",
                well.colour,
                place,
                ("APPROACHING_GARGAMEL_2", "FINDING_CYLINDER", "APPROACHING_CYLINDER"),
            )
        ]
    if kind == "ring_moved":
        ring = of_the_brides_colour(world.rings, world)
        place = wall_place_near(world, ring.x, ring.y, 1.5) or wall_place_near(world, ring.x, ring.y, 0.8)
        return [MoveTrusted("ring", ring.colour, place, ("FINDING_RING", "APPROACHING_RING"))]
    if kind == "ring_nudged":  # the pick closes on air: the hook reads empty and the ring is measured again
        ring = of_the_brides_colour(world.rings, world)
        place = wall_place_near(world, ring.x, ring.y, RING_NUDGE_M)
        if place is None:
            raise ValueError(
                f"{world.name}: no wall place {RING_NUDGE_M}-{RING_NUDGE_M + 1.0} m from the "
                f"{ring.colour} ring to nudge it to"
            )
        return [MoveDuringTask("ring", ring.colour, place, f"{ring.colour} ring (pick-up point)")]
    if kind == "cube_on_path":
        return [DropCubeAhead(("FINDING_RING", "APPROACHING_RING"))]
    if kind == "nodes_killed":
        return [
            KillNode("/brain", ("FINDING_WOMAN",)),
            KillNode("/movement", ("APPROACHING_CYLINDER",)),
            KillNode("/localiser", ("FINDING_RING",)),
        ]
    return []


def run_one(fault: Fault, world_name: str, seed: int, out: Path) -> dict:
    """One mission under `fault` (this process: its own roscore); the result as a dict."""
    from launcher import RosMaster, final_task_args

    from erazem_world import load_world
    from face_detector.node_config import prepare_recogniser

    world = load_world(world_name)
    prepare_recogniser(world)  # a new gallery is trained before the clock starts, as make run does
    master = RosMaster(sim_time=True, log_dir=out / "ros_logs").start()
    os.environ.update(ROS_MASTER_URI=master.uri, ROS_IP="127.0.0.1", ROS_LOG_DIR=str(master.log_dir))
    started, result = time.monotonic(), {"fault": fault.name, "world": world.name, "seed": seed}
    try:
        launch = master.roslaunch(
            "launch/final_task.launch",
            **final_task_args(
                world,
                out,
                real_time_factor=0.0,
                camera_width=320,
                camera_height=240,
                seed=seed,
                time_limit_s=TIME_LIMIT_S,
                **fault.launch,
            ),
        )
        import rospy
        from fault_drivers import LocalisationErrors, Watch, run_until_final

        rospy.init_node("bench_faults", disable_signals=True)
        watch, drivers = Watch(rospy), make_drivers(fault.drivers, world, seed)
        localisation = LocalisationErrors(rospy, watch)
        run_until_final(watch, lambda: [driver.poll(watch) for driver in drivers], WALL_LIMIT_S, launch.alive)
        localisation.stop()
        result["localisation"] = localisation_figures(localisation.errors, drivers)
        np.savetxt(
            out / "localisation_errors.txt",
            np.array(localisation.errors).reshape(-1, 3),
            fmt="%.3f",
            header="sim s, position error m, heading error rad (localiser vs ground truth)",
        )
        result.update(
            state=watch.state or "none",
            sim_s=round(rospy.get_time(), 1),
            wall_s=round(time.monotonic() - started, 1),
            injected=[d.done for d in drivers],
            not_injected=[type(d).__name__ for d in drivers if not d.done],
            collisions=sum(e.get("event") == "collision" for e in watch.events),
            touched=[
                f"{e.get('with')} at {float(e.get('time', 0.0)):.1f} s"
                for e in watch.events
                if e.get("event") == "collision"
            ],
        )
        # '' when /sim/events bear a DONE out (the bride got her ring, a coin is in her well)
        result["simulator"] = simulator_verdict(world, watch.events) if result["state"] == "DONE" else None
        rospy.signal_shutdown("mission over")
    finally:
        master.stop()
    logs = "\n".join(p.read_text(errors="replace") for p in (out / "ros_logs").rglob("*.log"))
    killed = {d["pid"] for d in result.get("injected", []) if "pid" in d}
    deaths = {(name, int(pid), int(code)) for name, pid, code in DIED_RE.findall(logs)}
    result["crashes"] = sorted(f"{name} (exit {code})" for name, pid, code in deaths if pid not in killed)
    result["timeouts"] = len(TIMEOUT_RE.findall(logs))
    try:
        result["reason"] = json.loads((out / "brain.json").read_text()).get("reason", "")
    except (OSError, ValueError):
        result["reason"] = "no brain.json"
    return result


def localisation_figures(errors: list[tuple[float, float, float]], drivers: list) -> dict:
    """The localiser against ground truth: largest position error, share of samples 10 cm or 5 deg
    or more off, and, after a kidnap, how long until it was back within 10 cm and 5 deg for good."""
    if not errors:
        return {}
    samples = np.array(errors)
    off = (samples[:, 1] >= 0.1) | (samples[:, 2] >= math.radians(5.0))
    figures = {"max_m": round(float(samples[:, 1].max()), 3), "share_off": round(float(off.mean()), 3)}
    kidnapped = next((d.done["sim_s"] for d in drivers if "teleported" in d.done), None)
    if kidnapped is not None:
        after = samples[:, 0] > kidnapped
        last_off = samples[after & off, 0]
        figures["back_for_good_s"] = round(float(last_off.max() - kidnapped), 1) if last_off.size else 0.0
    return figures


def borne_out(run: dict) -> bool:
    """A mission the brain ended DONE and the simulator's events bear out (runs from before the
    check, without a `simulator` entry, count on the brain's word)."""
    return run.get("state") == "DONE" and not run.get("simulator")


def summarise(runs: list[dict]) -> list[dict]:
    """One row per fault: success, sim time against the fault-free runs of the same world, crashes, time-outs, failures.

    The ratio is given as mean and median: a mission whose start turn misses Gargamel
    takes some 230 s longer whatever the fault, and the median keeps one such mission
    from hiding what the fault itself costs."""
    clean_by_world: dict[str, list[float]] = {}  # each run is compared within its own world
    for r in runs:
        if r["fault"] == "none" and borne_out(r):
            clean_by_world.setdefault(r["world"], []).append(r["sim_s"])
    clean_s = {world: statistics.mean(times) for world, times in clean_by_world.items()}
    rows = []
    for fault in dict.fromkeys(r["fault"] for r in runs):
        mine = [r for r in runs if r["fault"] == fault]
        done = [r for r in mine if borne_out(r)]
        mean_s = statistics.mean(r["sim_s"] for r in done) if done else None
        ratios = [r["sim_s"] / clean_s[r["world"]] for r in done if r["world"] in clean_s]
        rows.append(
            {
                "fault": fault,
                "runs": len(mine),
                "done": len(done),
                "success": round(len(done) / len(mine), 3),
                "mean_sim_s": round(mean_s, 1) if mean_s else None,
                "vs_fault_free": round(statistics.mean(ratios), 2) if ratios else None,
                "median_vs_fault_free": round(statistics.median(ratios), 2) if ratios else None,
                "crashes": sum(len(r.get("crashes", [])) for r in mine),
                "timeouts": sum(r.get("timeouts", 0) for r in mine),
                "collisions": sum(r.get("collisions", 0) for r in mine),
                "failures": [
                    f"{r['world']}/{r['seed']}: {r.get('state')}: {r.get('reason', '')}"
                    + (f" (the simulator: {r['simulator']})" if r.get("simulator") else "")
                    for r in mine
                    if r not in done
                ],
            }
        )
    return rows


def print_table(rows: list[dict]) -> None:
    print(
        f"\n{'fault':20s} {'done':>7s} {'sim s':>7s} {'x clean':>8s} {'median x':>9s} {'crashes':>8s}"
        f" {'time-outs':>9s} {'collisions':>10s}"
    )
    for row in rows:
        sim = f"{row['mean_sim_s']:.0f}" if row["mean_sim_s"] else "-"
        ratio = f"{row['vs_fault_free']:.2f}" if row["vs_fault_free"] else "-"
        median = f"{row['median_vs_fault_free']:.2f}" if row.get("median_vs_fault_free") else "-"
        print(
            f"{row['fault']:20s} {row['done']:>3d}/{row['runs']:<3d} {sim:>7s} {ratio:>8s} {median:>9s} {row['crashes']:>8d}"
            f" {row['timeouts']:>9d} {row['collisions']:>10d}"
        )
        for failure in row["failures"]:
            print(f"    {failure}")


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--faults",
        nargs="+",
        default=[f.name for f in FAULTS if f.in_default],
        help="fault names (default all but those run by name only)",
    )
    parser.add_argument("--worlds", nargs="+", default=WORLDS, help="world names or paths")
    parser.add_argument("--runs", type=int, default=5, help="missions per fault and world")
    parser.add_argument(
        "--first-seed", type=int, default=1, help="seeds first..first+runs-1 (to add rounds to earlier ones)"
    )
    parser.add_argument(
        "--merge",
        nargs="+",
        type=Path,
        metavar="JSON",
        help="only tabulate the runs of these results files together",
    )
    parser.add_argument("--out", type=Path, default=RESULTS, help="results JSON")
    parser.add_argument("--one", nargs=3, metavar=("FAULT", "WORLD", "SEED"), help=argparse.SUPPRESS)
    parser.add_argument("--folder", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    by_name = {f.name: f for f in FAULTS}
    unknown = [name for name in args.faults if name not in by_name]
    if unknown:
        parser.error(f"unknown fault(s) {unknown}; known: {sorted(by_name)}")
    if args.one:  # a child: one mission, its result as JSON on the last line
        fault, world, seed = args.one
        print(json.dumps(run_one(by_name[fault], world, int(seed), args.folder)))
        return 0
    if args.merge:
        try:
            runs, complete = merged_runs(args.merge, set(args.faults))
        except (OSError, ValueError, KeyError) as exc:
            parser.error(f"cannot merge: {exc}")
        write_results(args.out, runs, complete=complete)
        print_table(summarise(runs))
        print(f"\nwrote {args.out} ({len(runs)} runs from {len(args.merge)} files)")
        return 0
    from launcher import run_with_deadline

    from erazem_world import WorldError, load_world

    for world in args.worlds:  # before the first mission, not as 13 failed ones
        try:
            load_world(world)
        except WorldError as exc:
            parser.error(f"{exc} (a generated world is written by worlds/generate.py --seed N)")
    runs, total = [], len(args.faults) * len(args.worlds) * args.runs
    rounds = [
        (seed, world, fault)
        for seed in range(args.first_seed, args.first_seed + args.runs)
        for world in args.worlds
        for fault in args.faults
    ]
    for seed, world, fault in rounds:  # round by round: a run stopped early has every fault about as often
        folder = Path(tempfile.mkdtemp(prefix=f"erazem-fault-{fault}-"))
        argv = [sys.executable, __file__, "--one", fault, world, str(seed), "--folder", str(folder)]
        done = run_with_deadline(argv, MISSION_PROCESS_LIMIT_S, cwd=ROOT)
        try:
            run = mission_result(done)
        except ValueError as exc:
            said = done.last_words()
            run = {
                "fault": fault,
                "world": world,
                "seed": seed,
                "state": "none",
                "reason": f"bench: {exc}" + (f"; the mission's last words: {said}" if said else ""),
            }
        run["folder"] = str(folder)
        runs.append(run)
        print(
            f"[bench_faults] {len(runs)}/{total} {fault} {Path(world).stem} seed {seed}: {run.get('state')}"
            f" at {run.get('sim_s', '-')} sim s ({run.get('wall_s', '-')} wall s) {run.get('reason', '')}",
            flush=True,
        )
        write_results(args.out, runs, complete=len(runs) == total)
    print_table(summarise(runs))
    print(f"\nwrote {args.out}")
    return 0


def mission_result(done) -> dict:
    """The result line a `--one` mission process printed last; ValueError saying why there is none."""
    if done.timed_out:
        raise ValueError(f"the mission process hung{done.killed_note()}")
    lines = done.stdout.strip().splitlines()
    if not lines:
        raise ValueError(f"the mission process printed no result (exit {done.returncode})")
    return json.loads(lines[-1])


def merged_runs(files: list[Path], faults: set[str]) -> tuple[list[dict], bool]:
    """The runs of several results files, of `faults` only, and whether every file was complete;
    the same (fault, world, seed) twice is an error."""
    runs, seen, complete = [], {}, True
    for path in files:
        results = json.loads(path.read_text())
        complete = complete and results["complete"]
        for run in results["runs"]:
            if run["fault"] not in faults:
                continue
            key = (run["fault"], run["world"], run["seed"])
            if key in seen:
                raise ValueError(f"{key} is in both {seen[key]} and {path}")
            seen[key] = path
            runs.append(run)
    return runs, complete


def write_results(out: Path, runs: list[dict], complete: bool) -> None:
    """The table so far and every run (after each mission, so a run stopped early keeps its figures)."""
    out.parent.mkdir(parents=True, exist_ok=True)
    results = {"rows": summarise(runs), "runs": runs, "cores": os.cpu_count(), "complete": complete}
    out.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    raise SystemExit(main())
