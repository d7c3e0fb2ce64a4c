"""How well the listener understands: spoken test answers, noise, recognition, the brain's parsers.

Bench code, neither robot nor simulator (it reads both: the simulator's templates, the robot's
recogniser and parsers). Tests and benchmarks only (tests/unit/test_speech_listener.py, bench/bench_speech.py): the answers
come in two sets, the simulator's own phrasings (pybullet_bridge.people's templates) and wordings
it never produces (`UNSEEN`, written for this measurement; 16 of its 24 sentences are not in the
recogniser's corpus either, the short ones such as "Red" or "Sure" are). An answer is *understood* when brain.dialogue's parser gives the true value from the
recognised text, *wrong* when it gives another value (the dialogue would act on it), *missed*
when it gives nothing (the dialogue asks again).
"""

from __future__ import annotations

import statistics
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, replace
from itertools import product

import numpy as np

from brain.dialogue import Preferences, parse_colour, parse_preferences, parse_yes_no
from erazem_speech.recogniser import Recogniser
from erazem_speech.vocabulary import TOPICS
from erazem_voice.audio import mix_at_snr, room_noise, to_int16
from erazem_voice.voices import DEFAULT_VOICES, VoiceSpec, synthesise
from pybullet_bridge import people

QUESTION_KINDS = TOPICS
PARSERS: dict[str, Callable[[str], object]] = {
    "preferences": parse_preferences,
    "colour": parse_colour,
    "yes_no": parse_yes_no,
}
ROLE = {"preferences": "gargamel", "colour": "woman", "yes_no": "woman"}


@dataclass(frozen=True)
class Case:
    """One spoken answer: its kind, wording, the value it means, and whose voice says it."""

    kind: str
    text: str
    truth: object
    wording: str  # "sim" or "unseen"
    voice: VoiceSpec
    topic: str | None = None  # the question it answers (vocabulary.TOPICS); None: its kind

    @property
    def question_topic(self) -> str | None:
        """The topic the listener decodes it under (the question the robot asked)."""
        return self.topic or (self.kind if self.kind in TOPICS else None)


def _fill(template: str, **values: str) -> str:
    caps = {k.capitalize(): v.capitalize() for k, v in values.items()}
    return template.format(**values, **caps)


UNSEEN: dict[str, tuple[tuple[str, object], ...]] = {
    "preferences": (
        ("Long hair, and dark", Preferences("dark", "long")),
        ("Short and blonde", Preferences("bright", "short")),
        ("I am into brunettes with long hair", Preferences("dark", "long")),
        ("Dark, short hair suits me", Preferences("dark", "short")),
        ("Bright hair that is long", Preferences("bright", "long")),
        ("Give me a blonde with short hair", Preferences("bright", "short")),
        ("Black hair, long, that is my taste", Preferences("dark", "long")),
        ("I would say short hair, bright", Preferences("bright", "short")),
    ),
    "colour": (
        ("Red", "red"),
        ("Blue is the one I like best", "blue"),
        ("I think green", "green"),
        ("Yellow, always yellow", "yellow"),
        ("White, of course", "white"),
        ("Black suits me best", "black"),
        ("Hmm, red I guess", "red"),
        ("Green is lovely", "green"),
    ),
    "yes_no": (
        ("Sure", True),
        ("Absolutely", True),
        ("Yeah, she is lovely", True),
        ("Yes, gladly", True),
        ("Nope", False),
        ("No, never", False),
        ("Certainly not", False),
        ("I do not think so", False),
    ),
}


def sim_cases() -> list[Case]:
    """The simulator's own answers: every template with every value (people.py)."""
    gargamel, women = DEFAULT_VOICES["gargamel"], DEFAULT_VOICES["woman"]
    cases = []
    for i, (template, colour, style) in enumerate(
        product(people.PREFERENCE_TEMPLATES, ("bright", "dark"), ("long", "short"))
    ):
        text = _fill(template, colour=colour, style=style)
        cases.append(
            Case("preferences", text, Preferences(colour, style), "sim", gargamel[i % len(gargamel)])
        )
    for i, (template, colour) in enumerate(
        product(people.COLOUR_TEMPLATES, ("black", "white", "red", "green", "blue", "yellow"))
    ):
        cases.append(Case("colour", _fill(template, colour=colour), colour, "sim", women[i % len(women)]))
    yes_no = [(t, True) for t in people.LIKES_TEMPLATES + people.MARRY_TEMPLATES]
    yes_no += [(t, False) for t in people.DISLIKES_TEMPLATES + people.REFUSE_TEMPLATES]
    for i, (text, truth) in enumerate(yes_no):
        voice = (
            gargamel[0]
            if text in people.LIKES_TEMPLATES + people.DISLIKES_TEMPLATES
            else women[i % len(women)]
        )
        cases.append(Case("yes_no", text, truth, "sim", voice))
    return cases


def unseen_cases() -> list[Case]:
    """Wordings the simulator never produces (most of them new to the recogniser's corpus too)."""
    cases = []
    for kind, items in UNSEEN.items():
        voices = DEFAULT_VOICES[ROLE[kind]]
        cases += [
            Case(kind, text, truth, "unseen", voices[i % len(voices)])
            for i, (text, truth) in enumerate(items)
        ]
    return cases


def non_answer_cases() -> list[Case]:
    """What the simulator says that is no answer (mumbles, greetings, 'what do you mean?'), in four
    voices: any value a parser takes from it is wrong (the dialogue should ask again)."""
    texts = people.MUMBLE_TEMPLATES + people.GREETING_TEMPLATES + people.NOT_UNDERSTOOD_TEMPLATES
    voices = (DEFAULT_VOICES["gargamel"][0], *DEFAULT_VOICES["woman"][:3])
    pairs = product((*texts, people.NOBODY_TO_JUDGE), voices)
    return [Case("non_answer", t, None, "sim", v, TOPICS[i % len(TOPICS)]) for i, (t, v) in enumerate(pairs)]


def _any_value(text: str) -> object:
    values = [parse(text) for parse in (parse_preferences, parse_colour, parse_yes_no)]
    return next((v for v in values if v is not None), None)


PARSERS["non_answer"] = _any_value


def noisy(samples: np.ndarray, snr: float, rng: np.random.Generator, pad_s: float = 0.3) -> np.ndarray:
    """The utterance in room noise at `snr` dB with `pad_s` of noise before and after, as int16."""
    noise = room_noise(len(samples) + int(2 * pad_s * 16000), rng)
    return to_int16(mix_at_snr(samples, noise, snr, lead_s=pad_s))


@dataclass
class Trial:
    """One case heard once: what was recognised and what the parser made of it."""

    case: Case
    snr: float
    heard: str
    value: object
    seconds: float
    audio_s: float

    @property
    def outcome(self) -> str:
        if self.case.truth is None:  # a non-answer: right when no parser takes a value from it
            return "understood" if self.value is None else "wrong"
        if self.value is None:
            return "missed"
        return "understood" if self.value == self.case.truth else "wrong"


def run_trials(
    recogniser: Recogniser,
    cases: Sequence[Case],
    snrs: Iterable[float],
    seed: int = 0,
    speech: dict[str, np.ndarray] | None = None,
) -> list[Trial]:
    """Every case at every SNR (noise seeded by `seed`); `speech` caches the synthesised sentences."""
    speech = {} if speech is None else speech
    trials = []
    for snr in snrs:
        rng = np.random.default_rng([seed, int(round(snr * 10))])
        for case in cases:
            key = f"{case.voice}|{case.text}"
            if key not in speech:
                speech[key] = synthesise(case.text, case.voice)
            heard = recogniser.recognise(noisy(speech[key], snr, rng), topic=case.question_topic)
            value = PARSERS[case.kind](heard.text)
            trials.append(Trial(case, snr, heard.text, value, heard.seconds, heard.audio_s))
    return trials


@dataclass
class Summary:
    """Rates and latency of a group of trials."""

    n: int
    understood: float
    wrong: float
    missed: float
    latency_median_s: float
    latency_max_s: float
    real_time_factor: float  # decoding seconds per second of audio
    examples: list[str] = field(default_factory=list)


def summarise(trials: Sequence[Trial], examples: int = 3) -> Summary:
    """The understood / wrong / missed shares, the decoding time and a few failures to read."""
    n = len(trials)
    if n == 0:
        return Summary(0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    count = {o: sum(t.outcome == o for t in trials) / n for o in ("understood", "wrong", "missed")}
    seconds = [t.seconds for t in trials]
    failures = [f"{t.case.text!r} -> {t.heard!r}" for t in trials if t.outcome != "understood"]
    return Summary(
        n,
        count["understood"],
        count["wrong"],
        count["missed"],
        statistics.median(seconds),
        max(seconds),
        sum(seconds) / max(sum(t.audio_s for t in trials), 1e-9),
        failures[:examples],
    )


def in_every_voice(cases: Iterable[Case]) -> list[Case]:
    """Each case spoken in every voice of its speaker's role (Gargamel's one, the women's five), so
    that a figure per voice has every wording behind it."""
    gargamel = DEFAULT_VOICES["gargamel"]
    out = []
    for case in cases:
        voices = gargamel if case.voice in gargamel else DEFAULT_VOICES["woman"]
        out += [replace(case, voice=voice) for voice in voices]
    return out
