"""The people of the world: who can hear the robot, and what they answer.

A person hears a question only when the robot stands within `hearing_range_m`
of the face, in front of it, and looks at it (docs/contract.md). The
intent comes from keywords of the question; the answer is worded from several
templates chosen by a seeded RNG, so the brain has to understand free wording.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from erazem_geometry.transforms import normalize_angle
from erazem_world.world import Person, World

PREFERENCE_TEMPLATES = (
    "I like women with {style} {colour} hair",
    "{Colour} hair, and {style} please",
    "I prefer {style}, {colour} hair",
    "Women with {style} hair, {colour} if possible",
    "My type has {colour} hair, worn {style}",
)
LIKES_TEMPLATES = ("Yes, I like her", "Oh yes, she is the one", "Yes, she is beautiful")
DISLIKES_TEMPLATES = ("No, I do not like her", "No, not her", "Hmm, no, she is not my type")
NOBODY_TO_JUDGE = "I do not see anybody to judge."
COLOUR_TEMPLATES = (
    "My favourite colour is {colour}",
    "I love {colour}",
    "{Colour}, definitely",
    "I like {colour} the most",
)
MARRY_TEMPLATES = ("Yes, I will marry him", "Of course, yes", "Yes, I would love to")
REFUSE_TEMPLATES = ("No, I will not marry him", "No way", "No, thank you")
GREETING_TEMPLATES = ("Hello", "Hi there", "Good day")
NOT_UNDERSTOOD_TEMPLATES = ("Sorry, what do you mean?", "I do not understand the question")
MUMBLE_TEMPLATES = ("mmhm... hrm", "hrm... mm", "uhm... mmh")


@dataclass(frozen=True)
class HearingConfig:
    """When a person hears the robot (config/bridge.yaml documents each)."""

    hearing_range_m: float = 1.0
    facing_tolerance_deg: float = 30.0
    mumble_probability: float = 0.0


def can_hear(person: Person, x: float, y: float, yaw: float, config: HearingConfig) -> bool:
    """True when the robot at (x, y, yaw) is close, in front of the face and facing it."""
    dx, dy = person.x - x, person.y - y
    distance = math.hypot(dx, dy)
    if distance > config.hearing_range_m or distance < 1e-6:
        return False
    in_front = (x - person.x) * math.cos(person.yaw) + (y - person.y) * math.sin(person.yaw) > 0.0
    bearing = abs(normalize_angle(math.atan2(dy, dx) - yaw))
    return in_front and bearing < math.radians(config.facing_tolerance_deg)


def _words(text: str) -> set[str]:
    return set(re.findall(r"[a-z]+", text.lower()))


def gargamel_intent(question: str) -> str:
    """'preferences', 'judge', 'greeting' or 'unknown' for a question to Gargamel."""
    words = _words(question)
    if words & {"her", "she", "this"}:
        return "judge"
    if words & {
        "prefer",
        "preference",
        "preferences",
        "hair",
        "type",
        "kind",
        "what",
        "like",
        "women",
        "woman",
    }:
        return "preferences"
    if words & {"hello", "hi", "greetings"}:
        return "greeting"
    return "unknown"


def woman_intent(question: str) -> str:
    """'colour', 'marry', 'greeting' or 'unknown' for a question to a woman."""
    words = _words(question)
    if words & {"colour", "color", "colours", "colors", "favourite", "favorite"}:
        return "colour"
    if words & {"marry", "marriage", "wed", "wife", "husband"}:
        return "marry"
    if words & {"hello", "hi", "greetings"}:
        return "greeting"
    return "unknown"


def _fill(template: str, **values: str) -> str:
    capitalised = {key.capitalize(): value.capitalize() for key, value in values.items()}
    return template.format(**values, **capitalised)


class People:
    """Every person of a world and the conversation state Gargamel's judgement needs."""

    def __init__(self, world: World, config: HearingConfig, seed: int):
        self.people = list(world.people)
        self.config = config
        self.rng = np.random.default_rng(seed)
        self.last_woman: str | None = None
        self.last_woman_time = -math.inf
        self.shown_image_time = -math.inf

    def image_shown(self, now: float) -> None:
        """A picture was published on /brain/shown_image."""
        self.shown_image_time = now

    def listener(self, x: float, y: float, yaw: float) -> Person | None:
        """The nearest person who can hear the robot, if any."""
        hearing = [p for p in self.people if can_hear(p, x, y, yaw, self.config)]
        return min(hearing, key=lambda p: math.hypot(p.x - x, p.y - y)) if hearing else None

    def answer(self, question: str, x: float, y: float, yaw: float, now: float) -> tuple[str, str] | None:
        """(person id, reply) for a question said at robot pose (x, y, yaw), or None if nobody hears."""
        person = self.listener(x, y, yaw)
        if person is None:
            return None
        reply = self._reply(person, question)
        if person.role == "woman":
            self.last_woman, self.last_woman_time = person.id, now
        if self.rng.random() < self.config.mumble_probability:
            reply = self._pick(MUMBLE_TEMPLATES)
        return person.id, reply

    def _pick(self, templates: tuple) -> str:
        return templates[int(self.rng.integers(len(templates)))]

    def _reply(self, person: Person, question: str) -> str:
        if person.role == "gargamel":
            intent = gargamel_intent(question)
            if intent == "preferences":
                prefs = person.preferences or {}
                return _fill(
                    self._pick(PREFERENCE_TEMPLATES),
                    colour=str(prefs.get("hair_colour", "dark")),
                    style=str(prefs.get("hairstyle", "long")),
                )
            if intent == "judge":
                if self.last_woman is None or self.shown_image_time <= self.last_woman_time:
                    return NOBODY_TO_JUDGE
                liked = self.last_woman in person.likes
                return self._pick(LIKES_TEMPLATES if liked else DISLIKES_TEMPLATES)
        else:
            intent = woman_intent(question)
            if intent == "colour":
                return _fill(self._pick(COLOUR_TEMPLATES), colour=str(person.favourite_colour))
            if intent == "marry":
                return self._pick(MARRY_TEMPLATES if person.will_marry else REFUSE_TEMPLATES)
        if intent == "greeting":
            return self._pick(GREETING_TEMPLATES)
        return self._pick(NOT_UNDERSTOOD_TEMPLATES)
