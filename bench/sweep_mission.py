"""One mission of a sweep, isolated: `tools/run_final_task.py` in its own process group, with its own
ROS master (a free port), ROS_HOME, ROS_LOG_DIR and run folder, under a hard wall-clock limit.

No Ray here: `bench/sweep.py` runs `run_isolated_mission` as a Ray task, `bench/bench_mission.py`
shares the summary's reading (`time_per_state`, `mission_row`). A mission that hangs is killed with
every process it started and comes back as a failed row saying so; so does one that left no summary.
"""

from __future__ import annotations

import json
import math
import os
import socket
import subprocess
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT / "bench") not in sys.path:
    sys.path.insert(0, str(ROOT / "bench"))

from launcher import die_with_parent, run_with_deadline  # noqa: E402 - bench/ is on the path only now
from mission_truth import misheard_answers, simulator_verdict  # noqa: E402

GENERATED_PREFIX = "gen:"
"""A world spec `gen:N` is the generator's world for seed N with its hard-case features drawn."""


@dataclass(frozen=True)
class Mission:
    """One cell of the sweep's grid."""

    world: str  # a world name, a path, or gen:SEED
    fault: str
    seed: int
    camera: str  # WxH

    @property
    def key(self) -> str:
        """Unique within a sweep: the row's name in the results and its run folder's."""
        world = self.world.replace(GENERATED_PREFIX, "gen_") if self.is_generated else Path(self.world).stem
        return f"{world}__{self.fault}__s{self.seed}__{self.camera}"

    @property
    def is_generated(self) -> bool:
        return self.world.startswith(GENERATED_PREFIX)


@dataclass(frozen=True)
class MissionSettings:
    """What every mission of a sweep shares."""

    runs_dir: str
    time_limit_s: float
    wall_limit_s: float
    real_time_factor: float
    launch_args: tuple[tuple[str, str], ...] = ()  # the fault's final_task.launch arguments
    commit: str = ""  # the driver's git commit: a cluster node whose checkout differs refuses the mission
    fault_drivers: bool = False  # an event fault: bench_faults.py --one runs the mission with its drivers


def time_per_state(states: list) -> dict[str, float]:
    """Sim seconds spent in each brain state (summed over visits)."""
    spent: dict[str, float] = {}
    for (t0, state), (t1, _) in zip(states, states[1:]):
        spent[state] = round(spent.get(state, 0.0) + t1 - t0, 1)
    return spent


FALSE_OBJECT_M = 0.5
"""A trusted object with no true one of its kind (and colour or person) this near is a false one."""


def trusted_objects_check(trusted: list[dict], world) -> dict:
    """The brain's trusted objects (brain.json's memory) against the world's truth: how many, the
    false ones (no true face of that person, ring or well of that colour within `FALSE_OBJECT_M`),
    the unlabelled ones (trusted as `unknown`, a true one of that kind within `FALSE_OBJECT_M`:
    there, only not yet named or coloured), and the largest distance of a true one from its truth."""
    truth = {
        "face": [(p.x, p.y, p.id) for p in world.people],
        "ring": [(r.x, r.y, r.colour) for r in world.rings],
        "cylinder": [(c.x, c.y, c.colour) for c in world.cylinders],
    }
    false, unlabelled, errors = [], [], []
    for obj in trusted:
        name = obj.get("label") if obj.get("type") == "face" else obj.get("colour")
        unnamed = name in (None, "", "unknown")
        near = [
            math.hypot(x - obj["x"], y - obj["y"])
            for x, y, what in truth.get(obj.get("type"), [])
            if unnamed or what == name
        ]
        text = f"{obj.get('type')} {name or '?'} at ({obj['x']:.2f}, {obj['y']:.2f})"
        if not near or min(near) > FALSE_OBJECT_M:
            false.append(text)
        elif unnamed:
            unlabelled.append(text)
        else:
            errors.append(min(near))
    return {
        "trusted_objects": len(trusted),
        "false_trusted": false,
        "unlabelled_trusted": unlabelled,
        "trusted_error_max_m": round(max(errors), 3) if errors else None,
    }


def mission_row(summary: dict, world) -> dict:
    """The figures of one mission from run_final_task's summary.json (`world`: the erazem_world.World)."""
    result = summary["result"]
    states = summary.get("states", [])
    sim = summary.get("sim_duration_s") or 0.0
    return {
        "result": result,
        "reason": summary.get("why"),
        "stop_reason": summary.get("stop_reason"),
        "last_state": states[-2][1] if len(states) > 1 else None,
        "sim_s": sim,
        "brain_start_s": round(states[0][0], 1) if states else None,  # sim s the robot spent starting up
        "real_time_factor": round(sim / summary["wall_duration_s"], 2)
        if summary.get("wall_duration_s")
        else None,
        "distance_m": summary.get("distance_m"),
        "questions": summary.get("questions"),
        "collisions": summary.get("event_counts", {}).get("collision", 0),
        "event_counts": summary.get("event_counts", {}),
        # '' when /sim/events bear a DONE out (the bride got her ring, a coin is in her well)
        "simulator": simulator_verdict(world, summary.get("events", [])) if result == "DONE" else None,
        # what the robot acted on that nobody said (speech:=audio): caught mishearings leave nothing
        "misheard": misheard_answers(world, summary.get("memory"), summary.get("events", [])),
        "localisation_error_m": summary.get("localisation_error_m"),
        "time_per_state_s": time_per_state(states),
        "state_sequence": [state for _, state in states],
        "master": summary.get("master"),
        **trusted_objects_check((summary.get("memory") or {}).get("objects", []), world),
    }


def borne_out(row: dict) -> bool:
    """DONE by the brain, and the simulator's events bear it out."""
    return row.get("result") == "DONE" and not row.get("simulator")


def _world_file(mission: Mission, run: Path) -> tuple[Path | str, list[str]]:
    """The world file the mission runs on (a generated one is written into its run folder) and its features."""
    if not mission.is_generated:
        import yaml

        from erazem_world import load_world
        from erazem_world.world import resolve_world_path

        load_world(mission.world)  # a world that does not load is this row's failure, before any launch
        data = yaml.safe_load(resolve_world_path(mission.world).read_text())
        return mission.world, list(data.get("features", []))  # a generated world written elsewhere has some
    from erazem_world.generator import generate_world_data, write_world

    seed = int(mission.world[len(GENERATED_PREFIX) :])
    path = run / f"gen_{seed}.yaml"
    data = generate_world_data(seed, path, features="draw")
    write_world(data, path)
    return path, list(data.get("features", []))


def run_isolated_mission(mission: Mission, settings: MissionSettings) -> dict:
    """Run one mission to its end or its wall limit; its row (a failed row says why)."""
    run = Path(settings.runs_dir) / mission.key
    run.mkdir(parents=True, exist_ok=True)
    row: dict = {"key": mission.key, **asdict(mission), "run_folder": str(run), "host": socket.gethostname()}
    started = time.monotonic()
    try:
        world_path, features = _world_file(mission, run)
    except Exception as exc:  # a generator or loader error is this row's failure, not the sweep's
        return {**row, "result": "bad world", "reason": f"{type(exc).__name__}: {exc}", "wall_s": 0.0}
    row["world_features"] = features
    if settings.fault_drivers:  # 320 x 240 and bench_faults' own limits, with the fault's drivers
        argv = [sys.executable, str(ROOT / "bench" / "bench_faults.py"), "--one", mission.fault]
        argv += [str(world_path), str(mission.seed), f"--folder={run / 'mission'}"]
        (run / "mission").mkdir(exist_ok=True)
    else:
        argv = _run_final_task_argv(mission, settings, world_path, run)
    logs = run / "ros_home"
    env = {**os.environ, "ROS_HOME": str(logs), "ROS_LOG_DIR": str(logs), "PYTHONUNBUFFERED": "1"}
    env.pop("ROS_MASTER_URI", None)  # the mission starts its own master on a free port
    done = run_with_deadline(
        argv, settings.wall_limit_s, cwd=ROOT, env=env, stdin=subprocess.DEVNULL, preexec_fn=die_with_parent
    )
    (run / "mission.log").write_text(done.stdout + done.stderr)
    row["wall_s"] = round(time.monotonic() - started, 1)
    if done.timed_out:
        return {
            **row,
            "result": "hung",
            "reason": f"the mission did not end{done.killed_note()}: {done.last_words()}",
        }
    from erazem_world import load_world

    if settings.fault_drivers:
        return {**row, **fault_run_row(done.stdout, done.returncode, done.last_words())}
    try:
        summary = json.loads((run / "mission" / "summary.json").read_text())
    except (OSError, ValueError) as exc:
        return {
            **row,
            "result": "no summary",
            "reason": f"exit {done.returncode}, {exc}; last words: {done.last_words()}",
        }
    row.update(mission_row(summary, load_world(world_path)))
    topdown = run / "mission" / "topdown.png"
    row["topdown"] = str(topdown) if topdown.exists() else None
    return row


def fault_run_row(stdout: str, returncode: int | None, last_words: str) -> dict:
    """The figures of a `bench_faults.py --one` mission (its result is the JSON on its last line)."""
    lines = stdout.strip().splitlines()
    try:
        run = json.loads(lines[-1])
    except (IndexError, ValueError):
        return {
            "result": "no summary",
            "reason": f"bench_faults --one exit {returncode}; last words: {last_words}",
        }
    return {
        "result": run.get("state"),
        "reason": run.get("reason"),
        "sim_s": run.get("sim_s"),
        "collisions": run.get("collisions"),
        "simulator": run.get("simulator"),
        "localisation_error_m": {"max": (run.get("localisation") or {}).get("max_m")},
        "crashes": run.get("crashes"),
        "timeouts": run.get("timeouts"),
        "injected": run.get("injected"),
        "not_injected": run.get("not_injected"),
    }


def _run_final_task_argv(mission: Mission, settings: MissionSettings, world_path, run: Path) -> list[str]:
    width, height = mission.camera.split("x")
    return [
        sys.executable,
        str(ROOT / "tools" / "run_final_task.py"),
        f"--world={world_path}",
        f"--out={run / 'mission'}",
        f"--real-time-factor={settings.real_time_factor}",
        f"--time-limit={settings.time_limit_s}",
        f"--seed={mission.seed}",
        f"--camera-width={width}",
        f"--camera-height={height}",
        *(f"--launch-arg={name}:={value}" for name, value in settings.launch_args),
    ]
