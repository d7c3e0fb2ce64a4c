"""The brain's progress on disk, so a restarted brain resumes instead of starting over.

After every state change the node writes one JSON file (`~memory_file`): the
state it entered and why, what the mission works on (the chosen woman, whether
it localised, its deadline in sim time), the memory, and the question counts.
The file is replaced atomically (written beside it, then renamed), so a brain
killed mid-write leaves the previous version, never a torn one.

roslaunch respawns a killed brain (`respawn="true"`) with the same `/run_id`;
the file records that id, so the new process resumes only a mission of its own
launch and a new `make run` that finds an old file starts afresh.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

from brain.automaton import FINAL_STATES, Mission, State
from brain.memory import Memory
from brain.talk import TalkStats
from erazem_ros.saved_state import saved_by_this_launch, tagged


@dataclass(frozen=True)
class Progress:
    """What a restarted brain takes back from the file."""

    state: State
    reason: str
    woman: str | None
    localised: bool
    moved: dict
    unanswered: dict
    missed_stands: dict
    deadline: float
    memory: dict
    questions: dict


def progress_data(mission: Mission, memory: Memory, run_id: str, questions: dict) -> dict:
    """The JSON-ready record of where the mission is now."""
    return tagged(
        {
            "state": mission.state.value,
            "reason": mission.reason,
            "mission": {
                "woman": mission.woman,
                "localised": mission.localised,
                "moved": dict(mission.moved),
                "missed_stands": {k: [list(s) for s in v] for k, v in mission.missed_stands.items()},
                "unanswered": dict(mission.unanswered),
                "deadline": mission.deadline if math.isfinite(mission.deadline) else None,
            },
            "memory": memory.to_dict(),
            "questions": dict(questions),
        },
        run_id,
    )


def save_progress(path: Path, data: dict) -> None:
    """Replace `path` with `data` atomically (a kill mid-write keeps the previous file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(path.name + ".partial")
    with open(partial, "w") as handle:
        json.dump(data, handle, indent=1)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(partial, path)


def load_progress(path: Path, run_id: str) -> tuple[Progress | None, str]:
    """(progress to resume, why) or (None, why the mission starts afresh)."""
    path = Path(path)
    if not path.exists():
        return None, f"no progress file {path}"
    try:
        data = json.loads(path.read_text())
        if not saved_by_this_launch(data, run_id):
            return None, f"{path} is from another launch (run {data.get('run_id')}, this is {run_id})"
        state = State(data["state"])
        if state in FINAL_STATES:
            return None, f"{path}: the mission already ended in {state.value}"
        mission = data["mission"]
        if mission.get("deadline") is None:
            return None, f"{path} has no deadline: the mission had not started"
        return (
            Progress(
                state=state,
                reason=str(data.get("reason", "")),
                woman=mission.get("woman"),
                localised=bool(mission.get("localised")),
                moved={str(k): int(v) for k, v in mission.get("moved", {}).items()},
                unanswered={str(k): int(v) for k, v in mission.get("unanswered", {}).items()},
                missed_stands={
                    str(k): [(float(b), float(d)) for b, d in v]
                    for k, v in mission.get("missed_stands", {}).items()
                },
                deadline=float(mission["deadline"]),
                memory=dict(data.get("memory", {})),
                questions=dict(data.get("questions", {})),
            ),
            f"resuming {state.value} from {path}",
        )
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
        return None, f"{path} is unreadable ({type(exc).__name__}: {exc}); starting afresh"


def resume(mission: Mission, memory: Memory, progress: Progress) -> None:
    """Put a new mission and memory where the saved ones were."""
    memory.restore(progress.memory)
    mission.state = progress.state
    mission.woman = progress.woman
    mission.localised = progress.localised
    mission.moved = dict(progress.moved)
    mission.unanswered = dict(progress.unanswered)
    mission.missed_stands = {k: list(v) for k, v in progress.missed_stands.items()}
    mission.deadline = progress.deadline


def load_start(path: Path) -> tuple[Progress, str]:
    """(a mission to start from, why) from `path`, a progress file of any launch or one written
    by hand (bench/bench_manipulation.py: "state", "mission": {"woman"}, "memory"); the
    mission gets a deadline of its own. Raises ValueError naming what is wrong with the file."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
        state = State(data["state"])
        if state in FINAL_STATES:
            raise ValueError(f"state {state.value} is final")
        mission = dict(data.get("mission", {}))
        return (
            Progress(
                state=state,
                reason=str(data.get("reason", "")),
                woman=mission.get("woman"),
                localised=False,  # a new launch: the robot localises first
                moved={},
                unanswered={},
                missed_stands={},
                deadline=math.inf,
                memory=dict(data.get("memory", {})),
                questions={},
            ),
            f"starting at {state.value} from {path}",
        )
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
        raise ValueError(f"~start_from {path} cannot be started from ({type(exc).__name__}: {exc})") from exc


def start_or_resume(
    mission: Mission,
    memory: Memory,
    stats: TalkStats,
    memory_file: str,
    run_id: str,
    start_from: str = "",
) -> tuple[bool, str]:
    """Go on where the brain that saved `memory_file` was (roslaunch respawned this one), or
    start afresh, at the state and with the memory of `start_from` if given (a benchmark's
    mission picked up half-way): (whether it resumed, the line to log). The question counts
    go on too."""
    progress, why = load_progress(Path(memory_file), run_id) if memory_file else (None, "no ~memory_file")
    if progress is not None:
        resume(mission, memory, progress)
        stats.restore(progress.questions)
        return True, f"brain: {why} ({progress.reason}), deadline at sim {progress.deadline:.0f} s"
    if start_from:
        start, started_why = load_start(Path(start_from))
        resume(mission, memory, start)
        return False, f"brain: a new mission ({why}), {started_why}"
    return False, f"brain: a new mission ({why})"
