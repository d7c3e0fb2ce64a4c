"""People: who hears the robot and how they answer."""

import math

from erazem_world.loader import load_world
from pybullet_bridge.people import (
    NOBODY_TO_JUDGE,
    HearingConfig,
    People,
    can_hear,
    gargamel_intent,
    woman_intent,
)

WORLD = load_world("tests/worlds/bridge_room.yaml")
GARGAMEL = WORLD.person("gargamel")  # face at (1.94, 0) looking along -x
WOMAN = WORLD.person("woman_a")  # face at (-1.0, 1.94) looking along -y


def test_hearing_needs_distance_facing_and_front():
    config = HearingConfig()
    assert can_hear(GARGAMEL, 1.2, 0.0, 0.0, config)
    assert not can_hear(GARGAMEL, 0.5, 0.0, 0.0, config), "1.44 m away"
    assert not can_hear(GARGAMEL, 1.2, 0.0, math.pi, config), "robot looks away"
    assert not can_hear(GARGAMEL, 1.2, 0.0, math.radians(40), config), "40 deg off"
    assert can_hear(GARGAMEL, 1.2, 0.0, math.radians(25), config)
    assert not can_hear(GARGAMEL, 2.5, 0.0, math.pi, config), "behind the wall"


def test_intents_from_free_wording():
    assert gargamel_intent("What kind of women do you like?") == "preferences"
    assert gargamel_intent("Which hair do you prefer?") == "preferences"
    assert gargamel_intent("Do you like her?") == "judge"
    assert gargamel_intent("What do you think of this woman?") == "judge"
    assert woman_intent("What is your favourite colour?") == "colour"
    assert woman_intent("Which color do you love?") == "colour"
    assert woman_intent("Will you marry Gargamel?") == "marry"
    assert woman_intent("Nice weather") == "unknown"


def test_answers_only_when_approached_and_in_varied_words():
    people = People(WORLD, HearingConfig(), seed=4)
    assert people.answer("What is your favourite colour?", 0.0, 0.0, 0.0, 1.0) is None
    replies = set()
    for i in range(20):
        who, reply = people.answer("What is your favourite colour?", -1.0, 1.2, math.pi / 2, 2.0 + i)
        assert who == "woman_a"
        assert "green" in reply.lower()
        replies.add(reply)
    assert len(replies) >= 3
    who, reply = people.answer("Will you marry Gargamel?", -1.0, 1.2, math.pi / 2, 30.0)
    assert reply.lower().startswith(("yes", "of course"))


def test_gargamel_preferences_and_judgement_after_the_picture():
    people = People(WORLD, HearingConfig(), seed=5)
    at_gargamel = (1.2, 0.0, 0.0)
    who, reply = people.answer("What kind of woman do you like?", *at_gargamel, 1.0)
    assert who == "gargamel" and "short" in reply.lower() and "bright" in reply.lower()
    assert people.answer("Do you like her?", *at_gargamel, 2.0)[1] == NOBODY_TO_JUDGE
    people.answer("What is your favourite colour?", -1.0, 1.2, math.pi / 2, 3.0)
    assert people.answer("Do you like her?", *at_gargamel, 4.0)[1] == NOBODY_TO_JUDGE, "no picture yet"
    people.image_shown(5.0)
    reply = people.answer("Do you like her?", *at_gargamel, 6.0)[1]
    assert reply.lower().startswith(("yes", "oh yes")), reply


def test_mumbling():
    people = People(WORLD, HearingConfig(mumble_probability=1.0), seed=6)
    reply = people.answer("What is your favourite colour?", -1.0, 1.2, math.pi / 2, 1.0)[1]
    assert "green" not in reply and ("mm" in reply or "hrm" in reply)
