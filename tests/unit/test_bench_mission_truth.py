"""The benchmarks check a DONE mission against the simulator's events (bench/mission_truth.py)."""

import sys

from erazem_world.loader import load_world
from support import REPO_ROOT

sys.path.insert(0, str(REPO_ROOT / "bench"))
from mission_truth import misheard_answers, simulator_verdict  # noqa: E402

ROOM = load_world(REPO_ROOT / "tests/worlds/mission_room.yaml")  # woman_a: green, will marry, liked


def event(kind: str, colour: str, woman: str | None = None) -> dict:
    return {"event": kind, "time": 1.0, "colour": colour, **({"woman": woman} if woman else {})}


def test_a_coin_and_the_ring_of_her_colour_brought_to_her_bear_out_done():
    events = [
        event("coin_tossed", "green"),
        event("ring_picked", "green"),
        event("ring_delivered", "green", "woman_a"),
    ]
    assert simulator_verdict(ROOM, events) == ""


def test_a_missing_coin_ring_or_bride_is_named():
    no_coin = simulator_verdict(ROOM, [event("ring_delivered", "green", "woman_a")])
    assert "woman_a (green)" in no_coin and "coins []" in no_coin
    wrong_ring = simulator_verdict(
        ROOM, [event("coin_tossed", "green"), event("ring_delivered", "red", "woman_a")]
    )
    assert "('woman_a', 'red')" in wrong_ring
    assert simulator_verdict(ROOM, []) != ""


def test_what_the_people_said_leaves_nothing_misheard():
    memory = {
        "preferences": ["bright", "short"],
        "favourite_colours": {"woman_a": "green"},
        "excluded_women": {},
    }
    assert misheard_answers(ROOM, memory, [event("ring_delivered", "green", "woman_a")]) == []
    assert misheard_answers(ROOM, None, []) == []


def test_every_answer_the_robot_acted_on_wrongly_is_named():
    memory = {
        "preferences": ["dark", "short"],
        "favourite_colours": {"woman_a": "black"},
        "excluded_women": {"woman_a": "she will not marry Gargamel"},
    }
    found = misheard_answers(ROOM, memory, [event("ring_delivered", "black", "woman_x")])
    assert found == [
        "Gargamel's preferences taken as dark short; he likes bright short",
        "woman_a's favourite colour taken as black; she likes green",
        "woman_a dropped as refusing; she will marry",
        "a ring handed to woman_x, whom Gargamel does not like",
    ]
    disliked = misheard_answers(ROOM, {"excluded_women": {"woman_a": "Gargamel does not like her"}}, [])
    assert disliked == ["woman_a dropped as disliked; Gargamel likes her"]
