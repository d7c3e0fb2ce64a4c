#!/usr/bin/env python3
"""Mission sweep on Ray: whole missions over a grid of worlds x faults x seeds x camera sizes.

Each mission is a Ray task (bench/sweep_mission.py) that runs `tools/run_final_task.py` in its
own process group with its own ROS master on a free port, ROS_HOME, ROS_LOG_DIR and run folder,
so missions side by side never see each other's topics. Locally Ray starts in this process
(`ray.init()`), with one mission per two cores unless `--parallel N`; `--address HOST:PORT` runs
the same sweep on an existing Ray cluster (docs/sweep.md). Faults are bench_faults.py's: sensor faults are launch arguments, event faults
(kidnap, moved objects, killed nodes) run through its `--one` with their drivers. A mission that hangs past
`--wall-limit`, or whose worker dies, is a failed row with its reason; Ctrl-C (or SIGTERM) stops a local sweep
without failed rows for what it had not finished, and kills those missions' processes. Rows are written to the
results JSON after every mission; a rerun with the same `--out` skips the rows already there
(`--retry-failed` runs the failed ones again). At the end the report is written
(bench/results/sweep.md and PNGs under bench/results/sweep/, see bench/sweep_report.py).
`--merge A.json B.json` runs nothing: it folds those sweeps into `--out`, the newest row per
mission winning and keeping the runs it replaced (bench/sweep_merge.py); `--note` says in the
table what the commit that ran these missions changed.

The default worlds are the default world and the generator's seeds 1021-1070 with their
hard-case features drawn (tests and benchmarks use seeds 1-42; 1-100 and 1000-1020 are kept for
development).

    python3 bench/sweep.py                                   # default + gen 1021-1070, fault-free
    python3 bench/sweep.py --worlds 10 --parallel 1          # default + gen 1021-1030
    python3 bench/sweep.py --worlds tests/worlds/mission_room.yaml --seeds 1 2 --parallel 2 --camera 320x240
    python3 bench/sweep.py --worlds default gen:1021-1025 --faults none depth_noise_x3 --seeds 1 2
    python3 bench/sweep.py --address 10.0.0.5:6379 --cpus-per-mission 2
    python3 bench/sweep.py --worlds gen:1062-1070 --out /tmp/v.json --note "the view memory"
    python3 bench/sweep.py --merge /tmp/v.json              # into bench/results/sweep.json
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import time
from dataclasses import asdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "bench"), str(ROOT / "tests")]

from sweep_merge import commit_summary, merge_rows, merge_tables  # noqa: E402 - bench/ is on the path only now
from sweep_mission import (  # noqa: E402
    GENERATED_PREFIX,
    Mission,
    MissionSettings,
    borne_out,
    run_isolated_mission,
)

RESULTS = ROOT / "bench" / "results" / "sweep.json"
# 1000-1020 ran in the first sweeps and fixes were tried on them: development seeds since
FRESH_SEEDS = range(1021, 1071)
"""Generated worlds no test or benchmark has used (those use 1-42; 1-100 are for development)."""
DEFAULT_WORLDS = ["default", f"{GENERATED_PREFIX}{FRESH_SEEDS.start}-{FRESH_SEEDS.stop - 1}"]
EVENT_FAULT_CAMERA = "320x240"
"""bench_faults.py --one runs its missions at this size."""
RAY_GRACE_S = 120.0
"""Wall s past a mission's own limit before the sweep gives its Ray task up as hung (worker stuck)."""
PROJECT_ENV_PREFIXES = (
    "ROS",
    "CMAKE_PREFIX_PATH",
    "PYTHONPATH",
    "PATH",
    "LD_LIBRARY_PATH",
    "PKG_CONFIG_PATH",
)
PROJECT_ENV_KEYS = (
    "VIRTUAL_ENV",
    "ERAZEM_ROOT",
    "PYTHONDONTWRITEBYTECODE",
    "OPENBLAS_NUM_THREADS",
    "OMP_NUM_THREADS",
    "MKL_NUM_THREADS",
)


def expand_worlds(specs: list[str]) -> list[str]:
    """World specs: a name or path, `gen:N`, `gen:A-B` (seeds A..B), or a number N (the default
    world and the first N fresh seeds)."""
    worlds: list[str] = []
    for spec in specs:
        if spec.isdigit():
            count = int(spec)
            worlds += ["default"] + [f"{GENERATED_PREFIX}{s}" for s in list(FRESH_SEEDS)[:count]]
        elif spec.startswith(GENERATED_PREFIX) and "-" in spec:
            first, last = (int(v) for v in spec[len(GENERATED_PREFIX) :].split("-"))
            worlds += [f"{GENERATED_PREFIX}{s}" for s in range(first, last + 1)]
        else:
            worlds.append(spec)
    return list(dict.fromkeys(worlds))


def sweep_faults() -> dict[str, tuple[tuple[tuple[str, str], ...], bool]]:
    """bench_faults.py's faults by name: their final_task.launch arguments, and whether they need
    drivers (an event fault: the mission runs through `bench_faults.py --one`, at 320 x 240)."""
    from bench_faults import FAULTS

    return {f.name: (tuple((k, str(v)) for k, v in f.launch.items()), bool(f.drivers)) for f in FAULTS}


def git_commit() -> str:
    """The checkout's commit, `-dirty` when tracked files differ from it (the missions ran that code)."""
    done = subprocess.run(
        ["git", "describe", "--always", "--dirty", "--abbrev=7"], cwd=ROOT, capture_output=True, text=True
    )
    return done.stdout.strip() or "unknown"


def project_env() -> dict[str, str]:
    """The project's environment (env.sh: ROS, the catkin workspace, the venv) for Ray's workers, so a
    worker started without `source env.sh` runs missions as this shell would."""
    return {
        key: value
        for key, value in os.environ.items()
        if key.startswith(PROJECT_ENV_PREFIXES) or key in PROJECT_ENV_KEYS
    }


def load_table(out: Path) -> dict:
    """An earlier run's sweep table (empty when there is no file)."""
    return json.loads(out.read_text()) if out.exists() else {}


def missions_to_run(grid: list[Mission], rows: list[dict], retry_failed: bool) -> list[Mission]:
    """Resuming: the missions of `grid` still to run, those without a row in `rows`; with
    `retry_failed`, also those whose row is a failure (its new row keeps it in `earlier_runs`)."""
    have = {r["key"] for r in rows if borne_out(r) or not retry_failed}
    return [m for m in grid if m.key not in have]


def write_results(out: Path, rows: list[dict], meta: dict) -> None:
    """The sweep's JSON, rewritten whole after every mission (atomically: a kill never tears it).
    Its `commit` says which commit ran which rows (sweep_merge.commit_summary) once they mix."""
    done = [r for r in rows if borne_out(r)]
    times = sorted(r["sim_s"] for r in done)
    table = {
        **meta,
        "commit": commit_summary(rows, meta.get("commit_notes")) if rows else meta.get("commit"),
        "missions_run": len(rows),
        "success_rate": round(len(done) / len(rows), 3) if rows else None,
        "sim_s_median_done": statistics.median(times) if times else None,
        "sim_s_p95_done": times[min(len(times) - 1, int(0.95 * len(times)))] if times else None,
        "failures": [
            {
                "key": r["key"],
                "result": r["result"],
                "reason": r.get("reason"),
                "simulator": r.get("simulator"),
            }
            for r in rows
            if not borne_out(r)
        ],
        "missions": rows,
    }
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = out.with_suffix(".json.partial")
    partial.write_text(json.dumps(table, indent=2) + "\n")
    partial.replace(out)


def progress_line(number: int, total: int, row: dict) -> str:
    verdict = "" if not row.get("simulator") else f" (the simulator: {row['simulator']})"
    verdict += f" (misheard: {'; '.join(row['misheard'])})" if row.get("misheard") else ""
    features = f" [{', '.join(row['world_features'])}]" if row.get("world_features") else ""
    return (
        f"[sweep] {number}/{total} {row['key']}: {row['result']} at {row.get('sim_s', '-')} sim s,"
        f" {row.get('wall_s', '-')} wall s: {row.get('reason') or ''}{verdict}{features}"
    )


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--worlds", nargs="+", default=DEFAULT_WORLDS, help="world specs (see above)")
    parser.add_argument("--faults", nargs="+", default=["none"], help="bench_faults.py's fault names")
    parser.add_argument("--seeds", nargs="+", type=int, default=[1], help="simulator seeds")
    parser.add_argument("--camera", nargs="+", default=["640x480"], help="Kinect sizes WxH")
    parser.add_argument(
        "--parallel", type=int, default=max(1, (os.cpu_count() or 2) // 2), help="local missions at once"
    )
    parser.add_argument("--cpus-per-mission", type=float, default=2.0, help="Ray CPUs one mission asks for")
    parser.add_argument("--address", help="an existing Ray cluster (HOST:PORT, or auto)")
    parser.add_argument("--time-limit", type=float, default=900.0, help="sim s the brain gets per mission")
    parser.add_argument(
        "--wall-limit", type=float, default=2400.0, help="wall s before a mission is killed as hung"
    )
    parser.add_argument("--real-time-factor", type=float, default=0.0, help="0 = as fast as the CPU allows")
    parser.add_argument("--out", type=Path, default=RESULTS, help=f"results JSON (default {RESULTS})")
    parser.add_argument("--runs-dir", type=Path, help="run folders (default runs/sweep-<out's name>)")
    parser.add_argument("--report", type=Path, help="report .md (default beside --out; its PNGs in <stem>/)")
    parser.add_argument("--retry-failed", action="store_true", help="run the failed rows of --out again")
    parser.add_argument("--note", help="what this checkout's commit changed, shown beside its rows")
    parser.add_argument(
        "--merge", nargs="+", type=Path, metavar="JSON", help="fold these sweeps into --out and run nothing"
    )
    args = parser.parse_args()
    if args.merge:
        return merge_into(args.out, args.merge, args.report)

    faults = sweep_faults()
    unknown = [name for name in args.faults if name not in faults]
    if unknown:
        parser.error(f"unknown fault(s) {unknown}; bench_faults.py's are: {sorted(faults)}")
    if any(faults[name][1] for name in args.faults) and args.camera != [EVENT_FAULT_CAMERA]:
        parser.error(
            f"event faults (with drivers) run at bench_faults.py's {EVENT_FAULT_CAMERA} only: --camera {EVENT_FAULT_CAMERA}"
        )
    if any(len(c.split("x")) != 2 or not all(v.isdigit() for v in c.split("x")) for c in args.camera):
        parser.error(f"--camera takes WxH sizes, got {args.camera}")
    worlds = expand_worlds(args.worlds)
    grid = [
        Mission(world, fault, seed, camera)
        for world in worlds
        for fault in args.faults
        for seed in args.seeds
        for camera in args.camera
    ]
    runs_dir = (args.runs_dir or ROOT / "runs" / f"sweep-{args.out.stem}").resolve()
    earlier = load_table(args.out)
    rows = earlier.get("missions", [])
    todo = missions_to_run(grid, rows, args.retry_failed)
    notes = dict(earlier.get("commit_notes", {}))
    if args.note:
        notes[git_commit()] = args.note
    meta = {
        "commit": git_commit(),
        "commit_notes": notes,
        "machine": {"cores": os.cpu_count(), "address": args.address or "local", "parallel": args.parallel},
        "worlds": worlds,
        "generated_seeds": [
            int(w[len(GENERATED_PREFIX) :]) for w in worlds if w.startswith(GENERATED_PREFIX)
        ],
        "faults": args.faults,
        "seeds": args.seeds,
        "camera": args.camera,
        "real_time_factor_asked": args.real_time_factor,
        "time_limit_s": args.time_limit,
        "grid_size": len(grid),
    }
    print(
        f"[sweep] {len(grid)} missions in the grid, {len(grid) - len(todo)} already in {args.out},"
        f" {len(todo)} to run; run folders under {runs_dir}",
        flush=True,
    )
    rows = run_on_ray(todo, rows, args, faults, runs_dir, meta)
    write_report_beside(args.out, args.report)
    return 0 if rows and all(borne_out(r) for r in rows) else 1


def write_report_beside(out: Path, report: Path | None) -> None:
    """The report of the table in `out` (default: the .md beside it, its PNGs in <stem>/)."""
    from sweep_report import write_report

    report = report or out.with_suffix(".md")
    write_report(json.loads(out.read_text()), report, report.parent / report.stem)
    print(f"[sweep] results {out}, report {report}", flush=True)


def merge_into(out: Path, sources: list[Path], report: Path | None) -> int:
    """`--merge`: `out`'s table and then each of `sources` folded into `out` (sweep_merge)."""
    missing = [str(p) for p in sources if not p.exists()]
    if missing:
        print(f"[sweep] nothing merged: no such sweep table {', '.join(missing)}", file=sys.stderr)
        return 2
    tables = ([load_table(out)] if out.exists() else []) + [load_table(p) for p in sources]
    rows, meta = merge_tables(tables)
    write_results(out, rows, meta)
    replaced = sum(len(r.get("earlier_runs", [])) for r in rows)
    print(
        f"[sweep] {len(rows)} rows in {out} ({replaced} earlier runs kept beside their re-runs)", flush=True
    )
    write_report_beside(out, report)
    return 0


def run_on_ray(
    todo: list[Mission], rows: list[dict], args, faults: dict, runs_dir: Path, meta: dict
) -> list[dict]:
    """Run `todo` as Ray tasks, appending each finished row to `rows` and the JSON; the rows."""
    import ray

    write_results(args.out, rows, {**meta, "complete": not todo})
    if not todo:
        return rows
    env = project_env()
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "bench"), str(ROOT / "tests"), env.get("PYTHONPATH", "")])
    runtime_env = {"env_vars": env}
    if args.address:
        ray.init(address=args.address, runtime_env=runtime_env, log_to_driver=False)
    else:
        ray.init(
            address="local",  # a Ray of its own, never one some `ray start` left running here
            num_cpus=int(args.parallel * args.cpus_per_mission),
            include_dashboard=False,
            log_to_driver=False,
            object_store_memory=100 * 1024**2,
            runtime_env=runtime_env,
        )
    signal.signal(signal.SIGTERM, stop_on_sigterm)  # `kill` stops a sweep as Ctrl-C does
    remote = ray.remote(max_retries=0, num_cpus=args.cpus_per_mission)(ray_mission)
    give_up_s = args.wall_limit + RAY_GRACE_S
    slots = (
        max(1, args.parallel)
        if not args.address
        else max(1, int(ray.cluster_resources().get("CPU", 2) // args.cpus_per_mission))
    )
    finished = 0
    pending = {}  # each task's give-up time: its turn in the queue, plus one mission's limit and grace
    for number, mission in enumerate(todo):
        settings = MissionSettings(
            str(runs_dir),
            args.time_limit,
            args.wall_limit,
            args.real_time_factor,
            faults[mission.fault][0],
            meta["commit"] if args.address else "",  # a local sweep's workers share its checkout
            faults[mission.fault][1],
        )
        pending[remote.remote(mission, settings)] = (
            mission,
            time.monotonic() + (number // slots + 1) * give_up_s,
        )
    try:
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1, timeout=10.0)
            for ref in ready:
                mission, _ = pending.pop(ref)
                row = {**collect(ref, mission, args.out, local=not args.address), "commit": meta["commit"]}
                rows = merge_rows(rows, [row])  # resumed sweeps mix commits; a retried row keeps its failure
                finished += 1
                print(progress_line(finished, len(todo), row), flush=True)
                write_results(args.out, rows, {**meta, "complete": not pending})
            for ref, (mission, give_up_at) in list(pending.items()):
                if time.monotonic() > give_up_at:
                    ray.cancel(ref, force=True)
                    pending.pop(ref)
                    row = {
                        "key": mission.key,
                        **asdict(mission),
                        "result": "hung",
                        "reason": f"its Ray task gave no answer {give_up_s:.0f} wall s after its turn came",
                        "commit": meta["commit"],
                    }
                    rows = merge_rows(rows, [row])
                    finished += 1
                    print(progress_line(finished, len(todo), row), flush=True)
                    write_results(args.out, rows, {**meta, "complete": not pending})
    except (KeyboardInterrupt, LocalRayGoneError) as stop:
        why = "interrupted" if isinstance(stop, KeyboardInterrupt) else f"stopped ({stop})"
        killed = 0 if args.address else stop_local_missions(runs_dir, [m for m, _ in pending.values()])
        print(
            f"[sweep] {why}: {len(pending)} missions not run ({killed} of their processes killed);"
            " rerun the same command to resume",
            flush=True,
        )
    finally:
        ray.shutdown()
    return rows


def stop_on_sigterm(signum, frame) -> None:
    """SIGTERM handler: stop as on Ctrl-C (a sweep started in the background of a script
    ignores SIGINT, so `kill PID` is how it is stopped)."""
    raise KeyboardInterrupt


class LocalRayGoneError(RuntimeError):
    """The sweep's own Ray (its raylet) died, as it does on Ctrl-C in the terminal: the missions
    it still held were not run, so they get no row and a rerun resumes them."""


LOCAL_RAY_GONE_ERRORS = ("LocalRayletDiedError", "NodeDiedError")
"""ray.exceptions raised for every task of a local sweep once its one node is gone."""


def stop_local_missions(runs_dir: Path, missions: list[Mission]) -> int:
    """Kill what the unfinished missions of a local sweep started (roscore, roslaunch, nodes,
    each in its own session, so found by the ROS_HOME in their run folder); how many processes."""
    from launcher import kill_processes_with_env_under

    return sum(kill_processes_with_env_under("ROS_HOME", runs_dir / m.key) for m in missions)


def ray_mission(mission: Mission, settings: MissionSettings) -> dict:
    """The Ray task: one isolated mission; a failed mission's top-down plot travels with its row
    (the run folder may be on another machine)."""
    here = git_commit()
    if settings.commit and here != settings.commit:
        return {
            "key": mission.key,
            **asdict(mission),
            "result": "wrong code",
            "reason": f"{ROOT} on this node is at {here}, the sweep at {settings.commit}",
        }
    row = run_isolated_mission(mission, settings)
    topdown = row.get("topdown")
    if not borne_out(row) and topdown and Path(topdown).exists():
        row["topdown_png"] = Path(topdown).read_bytes()
    return row


def collect(ref, mission: Mission, out: Path, local: bool = False) -> dict:
    """A finished task's row; a task whose worker died is a failed row saying so. On a `local`
    sweep whose own Ray died, LocalRayGoneError: that is the sweep stopping, not the mission failing."""
    import ray

    try:
        row = ray.get(ref)
    except ray.exceptions.RayError as exc:
        if local and type(exc).__name__ in LOCAL_RAY_GONE_ERRORS:
            raise LocalRayGoneError(f"{type(exc).__name__}: the local Ray is gone") from exc
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        return {
            "key": mission.key,
            **asdict(mission),
            "result": "worker lost",
            "reason": f"{type(exc).__name__}: {first}",
        }
    png = row.pop("topdown_png", None)
    if png:
        folder = out.parent / out.stem
        folder.mkdir(parents=True, exist_ok=True)
        (folder / f"{mission.key}_topdown.png").write_bytes(png)
        row["topdown_copy"] = str((folder / f"{mission.key}_topdown.png").relative_to(out.parent))
    return row


if __name__ == "__main__":
    sys.exit(main())
