"""Understanding people's free English answers, and the ask / re-ask / manual logic.

Pure library (no rospy, no threads): the brain node says what a
`Conversation` tells it on /greeter/say, feeds it what arrives on /speech/heard
(or a time-out), and falls back to a typed answer (terminal or /speech/manual)
after two failed spoken attempts (docs/contract.md, people and speech).

The parsers are keyword based on purpose: the answers are short, the
vocabulary is small, and a rule that fails says "not understood", which makes
the robot ask again instead of acting on a guess.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from erazem_world.world import COLOURS, HAIR_COLOURS, HAIRSTYLES  # the contract's labels, defined once

# --- the robot's questions -------------------------------------------------------------------
# Each must be understood by the simulated person as the intended question
# (pybullet_bridge.people.gargamel_intent / woman_intent; tests/unit/test_brain_dialogue.py checks it):
# a question to Gargamel about his preferences must not contain "her", "she" or "this" (those make
# it the judging question), a question to a woman about her colour must name "colour" or "favourite".

GARGAMEL_PREFERENCES_QUESTION = (
    "Hello Gargamel, what kind of woman do you like? Tell me the hair colour and hairstyle you prefer."
)
GARGAMEL_PREFERENCES_REASK = (
    "Sorry, I did not understand. Which hair colour, bright or dark, and which hairstyle, "
    "long or short, do you like in a woman?"
)
WOMAN_COLOUR_QUESTION = "Hello, what is your favourite colour?"
WOMAN_COLOUR_REASK = "Sorry, I did not understand. Please tell me your favourite colour."
GARGAMEL_JUDGE_QUESTION = "Do you like her? This is her picture."
GARGAMEL_JUDGE_REASK = "Sorry, I did not understand. Look at this picture: do you like her, yes or no?"
WOMAN_MARRY_QUESTION = "Will you marry Gargamel?"
WOMAN_MARRY_REASK = "Sorry, I did not understand. Will you marry Gargamel, yes or no?"
NOT_HEARD_PREFIX = "I did not hear an answer."
# Confirmations repeat what the robot understood and ask the same question again, so that a person
# (or the simulator's, by its intent keywords) answers it as the question itself: the reply is the
# value, and it is taken when it agrees with the guess or is heard with confidence.
GARGAMEL_JUDGE_CONFIRM = "I understood {answer}: you {verb} her. To be sure, do you like her, yes or no?"
WOMAN_MARRY_CONFIRM = (
    "I understood {answer}: you {verb} marry Gargamel. To be sure, will you marry Gargamel, yes or no?"
)
MANUAL_ANNOUNCEMENT = "I could not understand the answer. I will ask my operator."
# Colours the recogniser hears in place of another even when it is sure ("I love black" as "i love
# blue", 0.74-0.99, 17 of 960 colour answers in fresh noise at 20 dB; no other colour: docs/speech.md):
# with recognised speech one sure reply of these is checked by asking again, and taken when a
# second sure reply agrees (brain.yaml double_checked_colours; none for text, never misheard).
DOUBLE_CHECKED_COLOURS = ("blue",)
# Colours the recogniser never heard in place of another when unsure (0 of 86 such readings wrong;
# the wrong ones were blue, green and, from "Hello", yellow): an unsure reply of these is confirmed
# like an unsure yes/no, taken when the next reply agrees (brain.yaml confirmed_when_unsure).
CONFIRMED_WHEN_UNSURE = ("black", "red", "white")
WOMAN_COLOUR_CONFIRM = "I understood {answer}. To be sure, what is your favourite colour?"

KINDS = ("preferences", "colour", "judge", "marry")


@dataclass(frozen=True)
class Preferences:
    """Gargamel's preferences: hair colour (bright | dark) and hairstyle (long | short)."""

    hair_colour: str
    hairstyle: str

    def __post_init__(self) -> None:
        if self.hair_colour not in HAIR_COLOURS:
            raise ValueError(f"hair_colour must be one of {HAIR_COLOURS}, not {self.hair_colour!r}")
        if self.hairstyle not in HAIRSTYLES:
            raise ValueError(f"hairstyle must be one of {HAIRSTYLES}, not {self.hairstyle!r}")


# --- tokenising ------------------------------------------------------------------------------

_CONTRACTIONS = (
    (r"\bcan't\b", "can not"),
    (r"\bcannot\b", "can not"),
    (r"\bwon't\b", "will not"),
    (r"\bshan't\b", "shall not"),
    (r"\bain't\b", "am not"),
    (r"n't\b", " not"),
    (r"'m\b", " am"),
    (r"'re\b", " are"),
    (r"'ll\b", " will"),
    (r"'d\b", " would"),
    (r"'ve\b", " have"),
    (r"'s\b", " is"),
)
_CLAUSE_BREAK = re.compile(r"[,.;:!?()]|\b(?:but|although|though|however)\b|\s-\s")
# hesitations, and the letter names a listener hears when espeak reads a written mumble ("m m h")
_FILLER = re.compile(r"^(?:m+h*m*|h+m*|h+r+m*|r+|u+h*m*h*|e+r+m*|e+h+|e+r*m+|a+h+|o+h+)$")


def _normalise(text: str) -> str:
    text = text.lower().replace("\u2019", "'")
    for pattern, replacement in _CONTRACTIONS:
        text = re.sub(pattern, replacement, text)
    return text


def _clauses(text: str) -> list[list[str]]:
    """Lower-case words of each clause; punctuation and 'but' end a clause (the scope of a 'not')."""
    parts = _CLAUSE_BREAK.split(_normalise(text))
    clauses = [re.findall(r"[a-z]+", part) for part in parts]
    return [clause for clause in clauses if clause]


def _words(text: str) -> list[str]:
    return [word for clause in _clauses(text) for word in clause]


def _is_filler(word: str) -> bool:
    return bool(_FILLER.match(word))


def _contains(words: list[str], phrase: tuple[str, ...]) -> bool:
    n = len(phrase)
    return any(tuple(words[i : i + n]) == phrase for i in range(len(words) - n + 1))


# --- what is not an answer -------------------------------------------------------------------

_GREETING_PHRASES = (
    ("hello",),
    ("hi",),
    ("hey",),
    ("hiya",),
    ("howdy",),
    ("greetings",),
    ("good", "day"),
    ("good", "morning"),
    ("good", "afternoon"),
    ("good", "evening"),
    ("nice", "to", "meet", "you"),
    ("how", "are", "you"),
)
_GREETING_COMPANIONS = frozenset(
    {"there", "robot", "erazem", "gargamel", "dear", "friend", "sir", "madam", "to", "you", "too", "again"}
    | {"oh", "well", "and", "everyone", "little", "doing", "today", "lovely", "nice", "a"}
)
_NOT_UNDERSTOOD_PHRASES = (
    ("what", "do", "you", "mean"),
    ("what", "does", "that", "mean"),
    ("not", "understand"),
    ("pardon",),
    ("repeat",),
    ("come", "again"),
    ("say", "that", "again"),
    ("say", "again"),
    ("what", "was", "the", "question"),
    ("no", "idea", "what"),
    ("excuse", "me"),
)
_NOBODY_PHRASES = (
    ("anybody", "to", "judge"),
    ("anyone", "to", "judge"),
    ("nobody", "to", "judge"),
    ("not", "see", "anybody"),
    ("not", "see", "anyone"),
    ("not", "see", "a", "picture"),
    ("not", "see", "any", "picture"),
    ("no", "picture"),
    ("who", "is", "she"),
)


def is_mumble(text: str) -> bool:
    """True for a reply without words: empty, or only sounds such as 'mmhm... hrm'."""
    words = _words(text)
    return all(_is_filler(word) for word in words)


def is_greeting(text: str) -> bool:
    """True when the reply only greets ('Hello', 'Hi there', 'Good day'): a greeting is not an answer."""
    words = [word for word in _words(text) if not _is_filler(word)]
    found = False
    i = 0
    while i < len(words):
        phrase = next((p for p in _GREETING_PHRASES if tuple(words[i : i + len(p)]) == p), None)
        if phrase is not None:
            found = True
            i += len(phrase)
        elif words[i] in _GREETING_COMPANIONS:
            i += 1
        else:
            return False
    return found


def is_not_understood(text: str) -> bool:
    """True when the person did not understand the question ('Sorry, what do you mean?')."""
    words = _words(text)
    return words in (["what"], ["sorry"], ["sorry", "what"]) or any(
        _contains(words, phrase) for phrase in _NOT_UNDERSTOOD_PHRASES
    )


def is_nobody_to_judge(text: str) -> bool:
    """True when Gargamel says he sees nobody to judge: the picture was not shown first."""
    words = _words(text)
    return any(_contains(words, phrase) for phrase in _NOBODY_PHRASES)


def non_answer_reason(text: str) -> str | None:
    """'mumble', 'greeting', 'not_understood', 'nobody_to_judge', or None when the reply may be an answer."""
    if is_mumble(text):
        return "mumble"
    if is_greeting(text):
        return "greeting"
    if is_nobody_to_judge(text):
        return "nobody_to_judge"
    if is_not_understood(text):
        return "not_understood"
    return None


# --- negation-aware keyword matching ---------------------------------------------------------

_NEGATORS = frozenset({"not", "no", "never", "without", "nor", "neither"})


def _find_values(
    text: str, lexicon: dict[str, str], scope_words: frozenset[str] = frozenset()
) -> tuple[set[str], set[str]]:
    """(asserted values, negated values) of the lexicon's words in the text.

    A negator ('not', 'no', 'never', 'without') negates the first lexicon word after it in the
    same clause: "I do not like short hair" negates 'short'; "blue, not red" asserts blue only.
    A word of `scope_words` (another attribute's word) also ends the negation's scope, so that in
    "not short dark hair" only 'short' is denied.
    """
    asserted: set[str] = set()
    negated: set[str] = set()
    for clause in _clauses(text):
        pending_negation = False
        for word in clause:
            if word in _NEGATORS:
                pending_negation = True
            elif word in lexicon:
                (negated if pending_negation else asserted).add(lexicon[word])
                pending_negation = False
            elif word in scope_words:
                pending_negation = False
    return asserted, negated


def _resolve(asserted: set[str], negated: set[str], values: tuple[str, ...]) -> str | None:
    """One value from what was asserted and denied; None when it is missing or contradictory."""
    if len(asserted) == 1:
        value = next(iter(asserted))
        return None if value in negated else value
    if not asserted and len(values) == 2 and len(negated) == 1:
        return next(v for v in values if v not in negated)
    return None


# --- preferences -----------------------------------------------------------------------------

_HAIR_COLOUR_WORDS: dict[str, str] = {
    word: "bright"
    for word in (
        "bright",
        "brighter",
        "blonde",
        "blondes",
        "blond",
        "blonds",
        "blondie",
        "fair",
        "light",
        "lighter",
        "golden",
        "gold",
        "yellow",
        "yellowish",
        "platinum",
        "flaxen",
        "sandy",
        "pale",
    )
} | {
    word: "dark"
    for word in (
        "dark",
        "darker",
        "brunette",
        "brunettes",
        "black",
        "brown",
        "raven",
        "chestnut",
        "ebony",
        "jet",
        "brunet",
    )
}
_HAIRSTYLE_WORDS: dict[str, str] = {
    word: "long" for word in ("long", "longer", "lengthy", "flowing", "longhaired")
} | {
    word: "short" for word in ("short", "shorter", "cropped", "bob", "bobbed", "pixie", "buzz", "shorthaired")
}

_HAIR_COLOUR_SCOPE = frozenset(_HAIR_COLOUR_WORDS)
_HAIRSTYLE_SCOPE = frozenset(_HAIRSTYLE_WORDS)


def parse_preferences(text: str) -> Preferences | None:
    """Hair colour and hairstyle from free wording, in any order; None unless both are clear.

    Synonyms ('blonde', 'fair', 'brunette', 'cropped', ...) are mapped to the contract's values.
    A denied value of a two-valued attribute means the other one ("not short" -> long) when
    nothing else is said about it; contradictions ("long or short") give None.
    """
    if non_answer_reason(text) is not None:
        return None
    colour = _resolve(*_find_values(text, _HAIR_COLOUR_WORDS, _HAIRSTYLE_SCOPE), HAIR_COLOURS)
    style = _resolve(*_find_values(text, _HAIRSTYLE_WORDS, _HAIR_COLOUR_SCOPE), HAIRSTYLES)
    if colour is None or style is None:
        return None
    return Preferences(hair_colour=colour, hairstyle=style)


# --- colours ---------------------------------------------------------------------------------

_COLOUR_WORDS: dict[str, str] = {
    **{w: "black" for w in ("black", "ebony", "jet", "onyx", "charcoal")},
    **{w: "white" for w in ("white", "ivory", "snow", "snowy", "cream")},
    **{w: "red" for w in ("red", "crimson", "scarlet", "ruby", "maroon", "cherry", "vermilion", "burgundy")},
    **{w: "green" for w in ("green", "emerald", "lime", "olive", "jade", "mint")},
    **{w: "blue" for w in ("blue", "navy", "azure", "cobalt", "sapphire", "indigo", "cyan", "turquoise")},
    **{w: "yellow" for w in ("yellow", "gold", "golden", "lemon", "amber", "mustard")},
}


def parse_colour(text: str) -> str | None:
    """One of the contract's colour labels from free wording ("Crimson, definitely" -> red); else None.

    Denied colours are dropped ("blue, not red" -> blue); two asserted colours are ambiguous (None).
    """
    if non_answer_reason(text) is not None:
        return None
    asserted, negated = _find_values(text, _COLOUR_WORDS)
    asserted -= negated
    return next(iter(asserted)) if len(asserted) == 1 else None


# --- yes / no --------------------------------------------------------------------------------

# Phrases matched longest first at each position; (polarity, strong). A strong signal is an
# explicit answer word; weak ones (a liking verb, a compliment) decide only when no strong one is there.
_YES_NO_PHRASES: dict[tuple[str, ...], tuple[bool, bool]] = {
    ("yes",): (True, True),
    ("yeah",): (True, True),
    ("yep",): (True, True),
    ("yup",): (True, True),
    ("yea",): (True, True),
    ("aye",): (True, True),
    ("y",): (True, True),
    ("sure",): (True, True),
    ("certainly",): (True, True),
    ("definitely",): (True, True),
    ("absolutely",): (True, True),
    ("indeed",): (True, True),
    ("ok",): (True, True),
    ("okay",): (True, True),
    ("affirmative",): (True, True),
    ("gladly",): (True, True),
    ("of", "course"): (True, True),
    ("why", "not"): (True, True),
    ("she", "is", "the", "one"): (True, True),
    ("no", "doubt"): (True, True),
    ("no", "problem"): (True, True),
    ("no", "question"): (True, True),
    ("with", "pleasure"): (True, True),
    ("not", "bad"): (True, False),
    ("like",): (True, False),
    ("love",): (True, False),
    ("adore",): (True, False),
    ("marry",): (True, False),
    ("want",): (True, False),
    ("accept",): (True, False),
    ("agree",): (True, False),
    ("beautiful",): (True, False),
    ("pretty",): (True, False),
    ("lovely",): (True, False),
    ("gorgeous",): (True, False),
    ("perfect",): (True, False),
    ("wonderful",): (True, False),
    ("happy",): (True, False),
    ("glad",): (True, False),
    ("nope",): (False, True),
    ("nah",): (False, True),
    ("n",): (False, True),
    ("negative",): (False, True),
    ("no", "way"): (False, True),
    ("no", "thank", "you"): (False, True),
    ("no", "thanks"): (False, True),
    ("not", "her"): (False, True),
    ("not", "my", "type"): (False, True),
    ("not", "at", "all"): (False, True),
    ("not", "really"): (False, True),
    ("rather", "not"): (False, True),
    ("not", "in", "a", "million", "years"): (False, True),
    ("dislike",): (False, False),
    ("hate",): (False, False),
    ("refuse",): (False, False),
    ("reject",): (False, False),
    ("decline",): (False, False),
    ("ugly",): (False, False),
    ("mind",): (False, False),
}
_MAX_PHRASE = max(len(phrase) for phrase in _YES_NO_PHRASES)
_YES_NO_NEGATORS = frozenset({"not", "never", "no"})
_END_OF_CLAUSE_YES = (("i", "do"), ("i", "will"), ("i", "would"), ("she", "is"), ("i", "am"))


# Words that start a new sentence after an answering "no" ("no she is not", "no I would not"),
# where a determiner "no" is followed by a noun ("no doubt", "she has no flaws").
_ANSWER_FOLLOWERS = frozenset({"i", "she", "he", "it", "that", "this", "we", "not", "never", "sorry"})


def _yes_no_signals(clause: list[str]) -> tuple[list[tuple[bool, bool]], bool]:
    """(signals, unsure) of one clause: negators flip the next signal; 'not sure' means unsure."""
    signals: list[tuple[bool, bool]] = []
    unsure = False
    negation = False
    i = 0
    first = next((k for k, w in enumerate(clause) if not _is_filler(w)), len(clause))
    while i < len(clause):
        match = next(
            (
                clause[i : i + n]
                for n in range(min(_MAX_PHRASE, len(clause) - i), 0, -1)
                if tuple(clause[i : i + n]) in _YES_NO_PHRASES
            ),
            None,
        )
        word = clause[i]
        if match is not None:
            polarity, strong = _YES_NO_PHRASES[tuple(match)]
            i += len(match)
            denied = i < len(clause) and (
                clause[i] == "not" or (clause[i] == "no" and match[0] not in ("yes", "yeah"))
            )
            if strong and polarity and denied:
                signals.append(
                    (False, True)
                )  # "definitely not", "of course not", a recogniser's "certainly no"
                i += 1
            elif negation:
                unsure = unsure or match == ["sure"]
                signals.append((not polarity, False))
            else:
                signals.append((polarity, strong))
            negation = False
            continue
        if word == "no" and (i == first or (i + 1 < len(clause) and clause[i + 1] in _ANSWER_FOLLOWERS)):
            # a clause that starts with "no" answers no; so does a "no" before a new sentence's subject,
            # as a recogniser writes it without the comma ("well no she is not my type")
            signals.append((False, True))
        elif word in _YES_NO_NEGATORS:
            negation = True
        i += 1
    if negation:
        signals.append((False, False))  # a dangling "not": "I do not think so", "I would never"
    elif tuple(clause[-2:]) in _END_OF_CLAUSE_YES and len(clause) == 2:
        signals.append((True, True))  # "I do.", "I will."
    return signals, unsure


def parse_yes_no(text: str) -> bool | None:
    """True / False for a free yes-or-no answer, None when it is not an answer or is contradictory.

    Explicit answers ("yes", "of course", "no way", "not her", "definitely not") decide; a liking
    verb or a compliment ("I like her", "she is beautiful", "I do not like her") decides only when
    no explicit answer is given. A "no" that is part of a yes ("no doubt", "no problem", "she has
    no flaws") or a "yes" denied in a no ("I would not say yes") does not flip the answer.
    """
    if non_answer_reason(text) is not None:
        return None
    strong: set[bool] = set()
    weak: set[bool] = set()
    for clause in _clauses(text):
        signals, unsure = _yes_no_signals(clause)
        if unsure:
            return None
        for polarity, is_strong in signals:
            (strong if is_strong else weak).add(polarity)
    decisive = strong or weak
    return next(iter(decisive)) if len(decisive) == 1 else None


# --- the conversation ------------------------------------------------------------------------


@dataclass(frozen=True)
class QuestionKind:
    """Everything a conversation needs about one question: wording, listener, parser."""

    name: str
    listener: str  # "gargamel" or "woman": who the question is for
    question: str
    reask: str
    manual_prompt: str
    parse: Callable[[str], Any]
    confirm: str | None = None  # the confirmation of an unsure answer (a yes/no that matters, a colour)
    confirm_verbs: tuple[str, str] = ("", "")  # a yes/no confirmation's verb for (yes, no)


QUESTION_KINDS: dict[str, QuestionKind] = {
    "preferences": QuestionKind(
        "preferences",
        "gargamel",
        GARGAMEL_PREFERENCES_QUESTION,
        GARGAMEL_PREFERENCES_REASK,
        "Type Gargamel's preferences: hair colour (bright or dark) and hairstyle (long or short), "
        "e.g. 'dark long'",
        parse_preferences,
    ),
    "colour": QuestionKind(
        "colour",
        "woman",
        WOMAN_COLOUR_QUESTION,
        WOMAN_COLOUR_REASK,
        "Type the woman's favourite colour (" + ", ".join(COLOURS) + ")",
        parse_colour,
        WOMAN_COLOUR_CONFIRM,
    ),
    "judge": QuestionKind(
        "judge",
        "gargamel",
        GARGAMEL_JUDGE_QUESTION,
        GARGAMEL_JUDGE_REASK,
        "Does Gargamel like the woman shown? Type yes or no",
        parse_yes_no,
        GARGAMEL_JUDGE_CONFIRM,
        ("like", "do not like"),
    ),
    "marry": QuestionKind(
        "marry",
        "woman",
        WOMAN_MARRY_QUESTION,
        WOMAN_MARRY_REASK,
        "Will the woman marry Gargamel? Type yes or no",
        parse_yes_no,
        WOMAN_MARRY_CONFIRM,
        ("will", "will not"),
    ),
}

_REASONS = {
    "mumble": "mumbled, no words",
    "greeting": "a greeting, not an answer",
    "not_understood": "the person did not understand the question",
    "nobody_to_judge": "Gargamel sees nobody to judge: the picture was not shown",
}


def confirmation_question(kind: QuestionKind, value: Any) -> str:
    """The sentence that repeats an unsure answer (or a sure colour to check) and asks again."""
    if kind.confirm is None:
        raise ValueError(f"the {kind.name} question has no confirmation")
    if isinstance(value, bool):
        verb = kind.confirm_verbs[0 if value else 1]
        return kind.confirm.format(answer="yes" if value else "no", verb=verb)
    return kind.confirm.format(answer=value)


@dataclass(frozen=True)
class Heard:
    """A reply as the listener delivered it: `sure` False when the recogniser's confidence was low
    (/speech/heard_unsure); text mode and typed answers are always sure."""

    text: str
    sure: bool = True


@dataclass(frozen=True)
class Outcome:
    """What a conversation decided after a reply, a time-out or a typed answer.

    status: 'answered' (value holds the answer), 'ask_again' (say the sentence in `say`),
    'ask_manual' (ask the operator with `prompt`, after saying `say` if it is set) or
    'failed' (give up; `reason` says why). `reason` always says why this outcome.
    """

    status: str
    value: Any = None
    say: str | None = None
    prompt: str | None = None
    reason: str = ""


class Conversation:
    """One question to one person: ask, re-ask after a failed attempt, then ask the operator.

    A failed attempt is a time-out, a mumble, a greeting, a "what do you mean?" or a reply the
    parser does not understand, or an answer heard with low confidence that is not confirmed. An
    unsure answer that can be confirmed (a yes/no that matters, the verdict or the marriage, and a
    colour of `confirmed_when_unsure`) is repeated and asked again ("I understood red. To be sure,
    what is your favourite colour?"); a next reply that agrees, or a sure one, answers, and any
    other is a failed attempt. Any other unsure answer is asked again in other words: two unsure
    blues that agree are not taken, as a mumble heard as "blue um it" and then "Black, definitely"
    heard as "blue definitely" (en-us+f4) agreed by chance, and the mission brought her a blue ring
    (gen_1021, audio, 30 % mumbled); the recogniser's confusions repeat between two tries, so only
    colours it never hears in place of another are confirmed by a second reading. A sure colour of
    `double_checked_colours` (heard in place of another even when sure; none for text) is checked
    by asking again and taken when a second sure reply agrees. A sure answer is taken at once.
    After `max_spoken_attempts` failures the answer is asked through the terminal or /speech/manual;
    a manual time-out (or `max_manual_attempts` typed answers that are not understood) ends the
    conversation as failed.
    """

    def __init__(
        self,
        kind: str,
        max_spoken_attempts: int = 2,
        max_manual_attempts: int = 3,
        double_checked_colours: Iterable[str] = (),
        confirmed_when_unsure: Iterable[str] = (),
    ):
        if kind not in QUESTION_KINDS:
            raise ValueError(f"unknown question kind {kind!r}; expected one of {KINDS}")
        if max_spoken_attempts < 1 or max_manual_attempts < 1:
            raise ValueError("max_spoken_attempts and max_manual_attempts must be at least 1")
        self.kind = QUESTION_KINDS[kind]
        self.max_spoken_attempts = max_spoken_attempts
        self.max_manual_attempts = max_manual_attempts
        self.phase = "spoken"  # "spoken" -> "manual" -> "done"
        self.spoken_failures = 0
        self.manual_failures = 0
        self.asked = 1  # spoken questions asked so far, the first one included
        self.value: Any = None
        self.answered_by: str | None = None  # "speech" or "manual" once answered
        self.failures: list[str] = []  # the reason of every failed attempt, in order
        self._next_say = self.kind.question
        self.unconfirmed: Any = None  # an unsure answer waiting for its confirmation
        self.double_checked = frozenset(double_checked_colours)
        self.confirmed_when_unsure = frozenset(confirmed_when_unsure)
        self.to_check: Any = None  # a sure colour of double_checked waiting for a second sure one
        self.confirmations = 0  # confirmation questions asked

    @property
    def done(self) -> bool:
        """True once answered or failed."""
        return self.phase == "done"

    def next_utterance(self) -> str:
        """The sentence to say now: the question, the re-ask wording after a failure, or the
        announcement that the operator is asked once the conversation went manual."""
        return self._next_say

    def can_confirm(self, value: Any) -> bool:
        """Whether an unsure `value` is confirmed by the next reply rather than asked again."""
        if self.kind.confirm is None:
            return False
        return self.kind.name != "colour" or value in self.confirmed_when_unsure

    def on_heard(self, text: str, sure: bool = True) -> Outcome:
        """A reply heard on /speech/heard (`sure`) or /speech/heard_unsure (the recogniser's
        confidence was low). An unsure answer that can be confirmed is repeated at once and taken
        when the next reply agrees with it (or a sure reply gives a value); any other unsure answer
        is asked again in other words, a failed attempt, and only a sure reply answers it."""
        self._require_open()
        value = self.kind.parse(text)
        pending, self.unconfirmed = self.unconfirmed, None
        if value is not None and sure and self.kind.name == "colour":
            if value in self.double_checked and value != self.to_check:
                return self._check_colour(value, text)
            if value == self.to_check:
                return self._answered(value, "speech", f"checked {value} by a second sure {text!r}")
        if value is not None and (sure or value == pending):
            if pending is None:
                return self._answered(value, "speech", f"understood {text!r}")
            how = "confirmed" if value == pending else "corrected"
            return self._answered(value, "speech", f"{how} the unsure {pending} by {text!r}")
        if pending is not None:
            return self._spoken_failure(
                f"confirmation of {pending} not understood: {text!r}", self.kind.reask
            )
        if value is not None:
            if self.can_confirm(value):
                self.unconfirmed = value
            if (
                self.phase == "manual"
            ):  # the operator is asked already; a sure (or confirming) reply still answers
                return Outcome("ask_manual", prompt=self.kind.manual_prompt, reason=f"unsure {text!r}")
            if self.unconfirmed is not None:
                self.confirmations += 1
                self._next_say = confirmation_question(self.kind, value)
                return Outcome(
                    "ask_again", say=self._next_say, reason=f"unsure {value} in {text!r}: confirming"
                )
            return self._spoken_failure(f"heard with low confidence: {text!r}", self.kind.reask)
        if self.phase == "manual":
            return Outcome("ask_manual", prompt=self.kind.manual_prompt, reason=f"ignored {text!r}")
        reason = non_answer_reason(text)
        detail = _REASONS[reason] if reason else "not understood"
        return self._spoken_failure(f"{detail}: {text!r}", self.kind.reask)

    def _check_colour(self, value: str, text: str) -> Outcome:
        """Ask again after a sure colour that the recogniser may have confused (not a failure)."""
        self.to_check = value
        self.confirmations += 1
        reason = f"sure {value} in {text!r}, one the recogniser confuses: asking again to check"
        if self.phase == "manual":
            return Outcome("ask_manual", prompt=self.kind.manual_prompt, reason=reason)
        self._next_say = confirmation_question(self.kind, value)
        return Outcome("ask_again", say=self._next_say, reason=reason)

    def on_timeout(self) -> Outcome:
        """Nobody answered in time (spoken question or manual prompt)."""
        self._require_open()
        self.unconfirmed = None
        if self.phase == "manual":
            self.phase = "done"
            reason = (
                f"no typed answer within the manual time-out after {self.spoken_failures} "
                "failed spoken attempts"
            )
            self.failures.append("manual time-out")
            return Outcome("failed", reason=reason)
        return self._spoken_failure(
            "no answer within the time-out", f"{NOT_HEARD_PREFIX} {self.kind.question}"
        )

    def on_manual(self, text: str) -> Outcome:
        """A typed answer (terminal or /speech/manual); accepted in any phase."""
        self._require_open()
        value = self.kind.parse(text)
        if value is not None:
            return self._answered(value, "manual", f"typed answer {text!r}")
        self.manual_failures += 1
        self.failures.append(f"typed answer not understood: {text!r}")
        if self.manual_failures >= self.max_manual_attempts:
            self.phase = "done"
            return Outcome(
                "failed", reason=f"{self.manual_failures} typed answers not understood, last {text!r}"
            )
        self.phase = "manual"
        return Outcome(
            "ask_manual", prompt=self.kind.manual_prompt, reason=f"typed answer not understood: {text!r}"
        )

    def _require_open(self) -> None:
        if self.done:
            raise RuntimeError(f"the {self.kind.name} conversation is over")

    def _answered(self, value: Any, by: str, reason: str) -> Outcome:
        self.phase = "done"
        self.value = value
        self.answered_by = by
        return Outcome("answered", value=value, reason=reason)

    def _spoken_failure(self, reason: str, reask: str) -> Outcome:
        self.spoken_failures += 1
        self.failures.append(reason)
        if self.spoken_failures >= self.max_spoken_attempts:
            self.phase = "manual"
            self._next_say = MANUAL_ANNOUNCEMENT
            return Outcome(
                "ask_manual",
                say=MANUAL_ANNOUNCEMENT,
                prompt=self.kind.manual_prompt,
                reason=f"{self.spoken_failures} failed spoken attempts, last: {reason}",
            )
        self._next_say = reask
        self.asked += 1
        return Outcome("ask_again", say=reask, reason=reason)
