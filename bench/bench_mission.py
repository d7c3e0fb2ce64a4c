#!/usr/bin/env python3
"""Mission benchmark: the whole match-maker task, `make run` style, on many worlds.

Each mission is `tools/run_final_task.py` (final_task.launch, brain included,
a private roscore, its own run folder) on one world; its summary.json gives
the result and why, sim and wall time, distance, questions asked and the
time spent in each brain state. Worlds: the default one and generated ones
(seeds fixed below); the default world once more with mumbling people
(probability 0.3). Writes bench/results/mission.json and prints a table.
Missions one after the other on one machine; bench/sweep.py runs a grid of them
on Ray (in parallel, on a cluster, resumable, over the fresh seeds 1021-1070).

    python3 bench/bench_mission.py                    # default + 10 generated + mumbling
    python3 bench/bench_mission.py --seeds 1 2 --no-mumble --camera 320x240
    python3 bench/bench_mission.py --speech audio --seeds 1 2 3 --out bench/results/mission_audio.json
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from mission_truth import simulator_verdict  # noqa: E402 - bench/ is on the path only now
from sweep_mission import time_per_state  # noqa: E402

from erazem_world.loader import load_world  # noqa: E402

RESULTS = ROOT / "bench" / "results" / "mission.json"
SEEDS = (1, 2, 3, 4, 5, 6, 7, 8, 9, 10)
MUMBLE = 0.3


def generated_world(seed: int, folder: Path) -> Path:
    """Write worlds/generate.py's world for `seed` into `folder`; return its path."""
    from erazem_world.generator import generate_world_data

    path = folder / f"gen_{seed}.yaml"
    path.write_text(yaml.safe_dump(generate_world_data(seed, path), sort_keys=False))
    return path


def run_mission(world: str, out: Path, args, mumble: float) -> dict:
    """One mission; its summary plus how it was run."""
    width, height = args.camera.split("x")
    command = [
        sys.executable,
        str(ROOT / "tools" / "run_final_task.py"),
        "--world",
        world,
        "--out",
        str(out),
        "--real-time-factor",
        str(args.real_time_factor),
        "--time-limit",
        str(args.time_limit),
        "--mumble",
        str(mumble),
        "--camera-width",
        width,
        "--camera-height",
        height,
        "--speech",
        args.speech,
        "--speech-snr",
        str(args.speech_snr),
    ]
    started = time.monotonic()
    with open(out.parent / f"{out.name}.log", "w") as log:
        subprocess.run(command, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, check=False)
    wall = time.monotonic() - started
    try:
        summary = json.loads((out / "summary.json").read_text())
    except (OSError, ValueError):
        return {
            "world": world,
            "result": "no summary",
            "why": f"see {out.parent / out.name}.log",
            "wall_s": wall,
        }
    collisions = summary.get("event_counts", {}).get("collision", 0)
    verdict = None  # '' when /sim/events bear a DONE out (the bride got her ring, a coin is in her well)
    if summary["result"] == "DONE":
        verdict = simulator_verdict(load_world(world), summary.get("events", []))
    sim = summary.get("sim_duration_s") or 0.0
    return {
        "world": Path(world).stem,
        "mumble": mumble,
        "speech": args.speech,
        "result": summary["result"],
        "why": summary.get("why"),
        "last_state": summary["states"][-2][1] if len(summary["states"]) > 1 else None,
        "sim_s": sim,
        "wall_s": round(wall, 1),
        "real_time_factor": round(sim / summary["wall_duration_s"], 2)
        if summary.get("wall_duration_s")
        else None,
        "distance_m": summary.get("distance_m"),
        "questions": summary.get("questions"),
        "collisions": collisions,
        "simulator": verdict,
        "time_per_state_s": time_per_state(summary["states"]),
    }


def write_table(rows: list[dict], args, complete: bool) -> None:
    """bench/results/mission.json (or --out): every mission so far, the success rate and each failure."""
    done = [r for r in rows if r["result"] == "DONE" and not r.get("simulator")]
    done_default = [r["sim_s"] for r in done if r["world"] == "default" and not r.get("mumble")]
    table = {
        "machine": {"cores": os.cpu_count(), "python": platform.python_version()},
        "camera": args.camera,
        "speech": args.speech if args.speech == "text" else f"audio at {args.speech_snr:g} dB",
        "real_time_factor_asked": args.real_time_factor,
        "complete": complete,
        "success_rate": round(len(done) / len(rows), 3) if rows else None,
        "default_world_sim_s": done_default[0] if done_default else None,
        "sim_s_mean_done": round(sum(r["sim_s"] for r in done) / len(done), 1) if done else None,
        "real_time_factor_mean": round(sum(r.get("real_time_factor") or 0.0 for r in rows) / len(rows), 2)
        if rows
        else None,
        "failures": [
            {
                "world": r["world"],
                "state": r.get("last_state"),
                "why": r.get("why"),
                "simulator": r.get("simulator"),
            }
            for r in rows
            if r not in done
        ],
        "missions": rows,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(table, indent=2) + "\n")


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--seeds", type=int, nargs="*", default=list(SEEDS))
    parser.add_argument("--no-mumble", action="store_true", help="skip the mumbling run")
    parser.add_argument("--no-default", action="store_true", help="skip the default world")
    parser.add_argument("--camera", default="640x480", help="Kinect resolution WxH")
    parser.add_argument("--real-time-factor", type=float, default=0.0, help="0 = as fast as the CPU allows")
    parser.add_argument("--time-limit", type=float, default=900.0, help="sim s per mission")
    parser.add_argument("--out", type=Path, default=RESULTS, help=f"results JSON (default {RESULTS})")
    parser.add_argument(
        "--speech",
        choices=("text", "audio"),
        default="text",
        help="audio: espeak-ng people, pocketsphinx listener",
    )
    parser.add_argument("--speech-snr", type=float, default=20.0, help="audio: dB of speech over room noise")
    args = parser.parse_args()

    folder = Path(tempfile.mkdtemp(prefix="erazem-bench-mission-"))
    plan = [] if args.no_default else [("default", 0.0)]
    plan += [(str(generated_world(seed, folder)), 0.0) for seed in args.seeds]
    if not args.no_mumble:
        plan.append(("default", MUMBLE))
    rows: list[dict] = []
    for number, (world, mumble) in enumerate(plan, 1):
        name = f"{Path(world).stem}{'-mumble' if mumble else ''}"
        print(f"[{number}/{len(plan)}] {name} ...", flush=True)
        row = run_mission(world, folder / name, args, mumble)
        rows.append(row)
        print(
            f"    {row['result']:8s} sim {row.get('sim_s', 0):6.0f} s  wall {row['wall_s']:6.0f} s"
            f"  {row.get('why')}",
            flush=True,
        )
        if row.get("simulator"):
            print(f"    but the simulator's events do not bear it out: {row['simulator']}", flush=True)
        write_table(rows, args, complete=number == len(plan))  # a cut-short run keeps what it measured
    done = [r for r in rows if r["result"] == "DONE" and not r.get("simulator")]
    print(
        f"\n{'world':16s} {'result':8s} {'sim s':>6s} {'wall s':>7s} {'RTF':>5s} {'m':>5s} {'asked':>5s} {'re':>3s}"
    )
    for r in rows:
        q = r.get("questions") or {}
        print(
            f"{r['world'] + ('-mumble' if r.get('mumble') else ''):16s} {r['result']:8s} {r.get('sim_s', 0):6.0f}"
            f" {r['wall_s']:7.0f} {r.get('real_time_factor') or 0:5.2f} {r.get('distance_m') or 0:5.1f}"
            f" {q.get('asked', 0):5d} {q.get('reasked', 0):3d}"
        )
    print(f"success {len(done)}/{len(rows)}; results in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
