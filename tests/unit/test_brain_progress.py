"""A killed brain's progress survives on disk, and a respawned one resumes from it, not from scratch."""

from __future__ import annotations

import json
import math

import pytest
from test_brain_automaton import GALLERY, story_body

from brain.automaton import Mission, MissionConfig, State
from brain.memory import Memory
from brain.progress import load_progress, progress_data, resume, save_progress, start_or_resume
from brain.talk import TalkStats

RUN = "run-1"


class KilledError(Exception):
    """The brain process dies right after saving this state."""


def mission_killed_in(body, path, state: State) -> Mission:
    mission = Mission(body, MissionConfig(time_limit_s=10_000.0))

    def on_state(entered: State, reason: str) -> None:
        save_progress(path, progress_data(mission, body.memory, RUN, {"asked": 3}))
        if entered == state:
            raise KilledError(state.value)

    mission.on_state = on_state
    with pytest.raises(KilledError):
        mission.run()
    return mission


@pytest.mark.parametrize(
    "killed_in", [State.APPROACHING_GARGAMEL_2, State.APPROACHING_CYLINDER, State.FINDING_RING]
)
def test_a_respawned_brain_goes_on_from_the_state_it_died_in_and_still_ends_done(tmp_path, killed_in):
    path = tmp_path / "brain.json"
    body = story_body()
    first = mission_killed_in(body, path, killed_in)
    before = list(body.calls)
    body.calls.clear()
    body.memory = Memory(GALLERY)  # a new process: nothing in memory but what the file gives back
    progress, why = load_progress(path, RUN)
    assert progress is not None, why
    assert why.startswith(f"resuming {killed_in.value}") and progress.questions == {"asked": 3}
    assert progress.woman == first.woman and progress.localised
    second = Mission(body, MissionConfig(time_limit_s=10_000.0))
    states = []
    second.on_state = lambda s, r: states.append((s, r))
    resume(second, body.memory, progress)
    assert second.run() == State.DONE, second.reason
    assert states[0] == (killed_in, "resumed after a restart of the brain")
    assert second.deadline == first.deadline, "the time limit counts from the first start"
    assert ("localise",) not in body.calls, "it does not find its bearings again"
    assert ("ask", "preferences", "gargamel") not in body.calls, "Gargamel is not asked again"
    assert ("ask", "preferences", "gargamel") in before
    assert body.memory.excluded_women.get("woman_1") == "Gargamel does not like her"


def test_another_launch_a_finished_mission_or_a_torn_file_start_afresh(tmp_path):
    path = tmp_path / "brain.json"
    mission_killed_in(story_body(), path, State.FINDING_WOMAN)
    assert load_progress(path, RUN)[0] is not None
    progress, why = load_progress(path, "run-2")
    assert progress is None and "from another launch (run run-1, this is run-2)" in why
    data = json.loads(path.read_text())
    data["state"] = "DONE"
    path.write_text(json.dumps(data))
    assert load_progress(path, RUN) == (None, f"{path}: the mission already ended in DONE")
    path.write_text(json.dumps(data)[:40])
    progress, why = load_progress(path, RUN)
    assert progress is None and "unreadable (JSONDecodeError" in why
    assert load_progress(tmp_path / "none.json", RUN) == (None, f"no progress file {tmp_path / 'none.json'}")


def test_saving_replaces_the_file_whole_and_leaves_nothing_beside_it(tmp_path):
    path = tmp_path / "run" / "brain.json"
    save_progress(path, {"state": "FINDING_WOMAN"})
    save_progress(path, {"state": "APPROACHING_WOMAN"})
    assert json.loads(path.read_text()) == {"state": "APPROACHING_WOMAN"}
    assert sorted(p.name for p in path.parent.iterdir()) == ["brain.json"]


def test_the_counts_of_moved_objects_unanswered_women_and_missed_stands_survive_a_restart(tmp_path):
    path = tmp_path / "brain.json"
    body = story_body()
    mission = Mission(body, MissionConfig(time_limit_s=10_000.0), state=State.FINDING_WOMAN, deadline=500.0)
    mission.moved, mission.unanswered = {"ring:green": 1}, {"woman_2": 1}
    mission.missed_stands = {"ring:green": [(-1.571, 0.35)]}
    save_progress(path, progress_data(mission, body.memory, RUN, {}))
    progress, why = load_progress(path, RUN)
    again = Mission(body, MissionConfig(time_limit_s=10_000.0))
    resume(again, Memory(GALLERY), progress)
    assert (again.moved, again.unanswered) == ({"ring:green": 1}, {"woman_2": 1}), why
    assert again.missed_stands == {"ring:green": [(-1.571, 0.35)]}


def test_start_or_resume_goes_on_with_the_saved_state_memory_and_question_counts(tmp_path):
    path = tmp_path / "brain.json"
    first = mission_killed_in(story_body(), path, State.FINDING_RING)
    body = story_body()
    body.memory = Memory(GALLERY)
    mission, stats = Mission(body, MissionConfig(time_limit_s=10_000.0)), TalkStats(asked=1, manual=4)
    resumed, line = start_or_resume(mission, body.memory, stats, str(path), RUN)
    assert resumed and line.startswith(f"brain: resuming FINDING_RING from {path} (")
    assert line.endswith(f"deadline at sim {first.deadline:.0f} s")
    assert mission.state == State.FINDING_RING and mission.woman == first.woman
    assert body.memory.objects() and (stats.asked, stats.reasked, stats.manual) == (3, 0, 4)


def test_start_or_resume_starts_afresh_without_a_file_of_this_launch(tmp_path):
    body = story_body()
    mission, stats = Mission(body, MissionConfig()), TalkStats()
    assert start_or_resume(mission, body.memory, stats, "", RUN) == (
        False,
        "brain: a new mission (no ~memory_file)",
    )
    path = tmp_path / "brain.json"
    resumed, line = start_or_resume(mission, body.memory, stats, str(path), RUN)
    assert not resumed and line == f"brain: a new mission (no progress file {path})"
    assert mission.state == State.FINDING_GARGAMEL and stats.asked == 0


def test_a_mission_starts_from_a_hand_written_state_with_a_deadline_of_its_own(tmp_path):
    """bench_manipulation's start: FINDING_CYLINDER for woman_3 (red), no run id; the robot
    localises first and the deadline is the new mission's; a progress file of this launch
    (a respawned brain) still wins over it."""
    start = tmp_path / "start.json"
    start.write_text(
        json.dumps(
            {
                "state": "FINDING_CYLINDER",
                "mission": {"woman": "woman_3"},
                "memory": {"favourite_colours": {"woman_3": "red"}, "preferences": ["dark", "long"]},
            }
        )
    )
    body = story_body()
    body.memory = Memory(GALLERY)
    mission = Mission(body, MissionConfig(time_limit_s=300.0))
    resumed, line = start_or_resume(mission, body.memory, TalkStats(), "", RUN, str(start))
    assert (
        not resumed
        and line == f"brain: a new mission (no ~memory_file), starting at FINDING_CYLINDER from {start}"
    )
    assert (mission.state, mission.woman, mission.localised) == (State.FINDING_CYLINDER, "woman_3", False)
    assert body.memory.favourite_colours == {"woman_3": "red"} and not math.isfinite(mission.deadline)
    own = tmp_path / "brain.json"
    mission_killed_in(story_body(), own, State.FINDING_RING)
    again = Mission(story_body(), MissionConfig())
    assert start_or_resume(again, Memory(GALLERY), TalkStats(), str(own), RUN, str(start))[0]
    assert again.state == State.FINDING_RING


@pytest.mark.parametrize(
    "content, named",
    [("{", "JSONDecodeError"), ('{"state": "DONE"}', "final"), ('{"state": "NAPPING"}', "NAPPING")],
)
def test_a_start_file_that_cannot_be_started_from_is_a_named_error(tmp_path, content, named):
    start = tmp_path / "start.json"
    start.write_text(content)
    body = story_body()
    with pytest.raises(ValueError, match=f"start_from {start} cannot be started from.*{named}"):
        start_or_resume(Mission(body, MissionConfig()), body.memory, TalkStats(), "", RUN, str(start))
