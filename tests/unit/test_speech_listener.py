"""The listener on recorded espeak-ng answers: understanding rate per question kind at two noise levels.

The answers (the simulator's own phrasings and wordings it never produces) are spoken by
espeak-ng in the people's voices in this test, mixed with room noise at 30 dB and 15 dB SNR and
recognised with the listener's chosen mode (domain_lm); brain.dialogue's parsers decide whether
the value was understood. Bounds are generous: bench/bench_speech.py has the measured figures.
"""

import shutil
import sys

import numpy as np
import pytest

from erazem_speech.recogniser import Recogniser, RecogniserConfig
from erazem_voice.audio import SAMPLE_RATE, AudioError
from support import REPO_ROOT

sys.path.insert(0, str(REPO_ROOT / "bench"))
from speech_eval import QUESTION_KINDS, run_trials, sim_cases, summarise, unseen_cases  # noqa: E402

pytestmark = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng not installed")

# the least share of answers understood at the first try, per kind (measured: README, speech)
BOUNDS = {
    30.0: {"preferences": 0.8, "colour": 0.7, "yes_no": 0.75},
    15.0: {"preferences": 0.7, "colour": 0.55, "yes_no": 0.6},
}
MAX_WRONG = 0.15  # a wrong value is worse than a re-ask: the dialogue acts on it


@pytest.fixture(scope="module")
def recogniser(tmp_path_factory):
    # the text comes from the first decode alone (the second opinion only lowers a confidence), so
    # the understanding rates below are the listener's without decoding every answer twice
    config = RecogniserConfig(mode="domain_lm", second_opinion_warp=0.0)
    return Recogniser(config, tmp_path_factory.mktemp("listener"))


@pytest.fixture(scope="module")
def speech():
    return {}


@pytest.mark.parametrize("snr", sorted(BOUNDS, reverse=True))
def test_understanding_rate_per_question_kind(recogniser, speech, snr):
    trials = run_trials(recogniser, sim_cases() + unseen_cases(), [snr], seed=11, speech=speech)
    report = []
    for kind in QUESTION_KINDS:
        s = summarise([t for t in trials if t.case.kind == kind], examples=5)
        report.append(f"{kind}: {s.understood:.2f} understood, {s.wrong:.2f} wrong of {s.n}; {s.examples}")
    print("\n".join(report))
    for kind in QUESTION_KINDS:
        s = summarise([t for t in trials if t.case.kind == kind], examples=5)
        assert s.understood >= BOUNDS[snr][kind], f"{snr} dB: " + "\n".join(report)
        assert s.wrong <= MAX_WRONG, f"{snr} dB: " + "\n".join(report)
    assert max(t.seconds for t in trials) < 10.0, "a decode took longer than the brain's reply time-out"


def test_the_questions_topic_model_hears_yellow_in_the_voice_that_the_whole_domain_model_did_not(recogniser):
    """en-us+f4 saying "yellow" was "yeah nope" (yes/no words) in every wording with one model
    for all questions; decoded as an answer to the colour question it is yellow."""
    from speech_eval import noisy

    from brain.dialogue import parse_colour
    from erazem_voice.voices import VoiceSpec, synthesise
    from pybullet_bridge.people import COLOUR_TEMPLATES

    voice = VoiceSpec("en-us+f4", 55, 155)
    rng = np.random.default_rng(3)
    heard = {"whole": [], "colour": []}
    for template in COLOUR_TEMPLATES:
        sound = noisy(synthesise(template.format(colour="yellow", Colour="Yellow"), voice), 20.0, rng)
        heard["whole"].append(recogniser.recognise(sound).text)
        heard["colour"].append(recogniser.recognise(sound, topic="colour").text)
    assert sum(parse_colour(t) == "yellow" for t in heard["colour"]) >= 3, heard
    assert sum(parse_colour(t) == "yellow" for t in heard["whole"]) <= 1, heard  # what it fixes


def test_silence_and_noise_alone_give_no_answer(recogniser):
    """No value from silence or noise, under any question's model (pocketsphinx may still make a
    short word of it, e.g. "it", depending on the noise it normalised to before: no answer either)."""
    from brain.dialogue import parse_colour, parse_preferences, parse_yes_no

    rng = np.random.default_rng(0)
    noise = (rng.standard_normal(SAMPLE_RATE) * 30).astype(np.int16)
    for topic in (None, "preferences", "colour", "yes_no"):
        for sound in (np.zeros(SAMPLE_RATE, dtype=np.int16), noise):
            heard = recogniser.recognise(sound, topic=topic).text
            assert len(heard.split()) <= 1, (topic, heard)
            assert parse_preferences(heard) is None and parse_colour(heard) is None, (topic, heard)
            assert parse_yes_no(heard) is None, (topic, heard)


def test_unusable_sound_is_refused_with_the_reason(recogniser):
    with pytest.raises(AudioError, match="8000 Hz"):
        recogniser.recognise(np.zeros(8000, dtype=np.int16), 8000)
    with pytest.raises(AudioError, match="too short"):
        recogniser.recognise(np.zeros(10, dtype=np.int16))


def test_an_unknown_mode_is_refused():
    with pytest.raises(ValueError, match="mode"):
        RecogniserConfig(mode="whisper")


def test_answer_confidence_is_the_least_answer_word_posterior_capped_by_the_mean():
    from erazem_speech.recogniser import answer_confidence, grade

    answer_words = {"red", "blue", "yes"}
    # a mumble forced into the colour model: one sure colour among unsure words
    mumble = [("my", 0.02), ("to", 0.09), ("judge", 0.95), ("red", 1.0), ("um", 0.1)]
    assert answer_confidence(mumble, answer_words) == pytest.approx(0.432)
    assert answer_confidence([("i", 0.99), ("love", 1.0), ("blue", 0.37)], answer_words) == 0.37
    assert answer_confidence([("yes", 0.98), ("please", 0.96)], answer_words) == pytest.approx(0.97)
    assert answer_confidence([("hello", 0.58)], answer_words) == 0.58  # no answer word: the mean
    assert answer_confidence([], answer_words) == 0.0
    assert [grade(c, 0.65, 0.3) for c in (0.97, 0.432, 0.1)] == ["sure", "unsure", "rejected"]


def test_two_decodes_agree_on_their_value_words_only():
    from erazem_speech.recogniser import same_values

    words = {"red", "green"}
    assert same_values(
        [("i", 0.9), ("love", 1.0), ("red", 0.8)], [("i", 0.5), ("like", 0.7), ("red", 0.9)], words
    )
    assert not same_values(
        [("i", 0.9), ("love", 1.0), ("red", 0.8)], [("i", 0.9), ("love", 1.0), ("green", 0.9)], words
    )
    assert not same_values([("red", 0.8)], [], words)


def test_the_second_opinion_keeps_a_clear_answer_sure(tmp_path):
    from speech_eval import noisy

    from erazem_voice.voices import VoiceSpec, synthesise

    twice = Recogniser(RecogniserConfig(second_opinion_warp=1.3), tmp_path)
    sound = noisy(synthesise("I love red", VoiceSpec("en-us+f2", 60, 160)), 30.0, np.random.default_rng(2))
    heard = twice.recognise(sound, topic="colour")
    assert "red" in heard.text.split() and heard.confidence >= 0.65, heard


def test_a_high_voice_is_decoded_warped_first_and_a_low_one_plain_first(tmp_path):
    from erazem_voice.voices import DEFAULT_VOICES, synthesise

    warped = Recogniser(RecogniserConfig(second_opinion_warp=1.3, warp_above_hz=160.0), tmp_path)
    high = synthesise("I love red", DEFAULT_VOICES["woman"][1])  # en-us+f3
    low = synthesise("I love red", DEFAULT_VOICES["gargamel"][0])  # en-us+m3
    assert warped._decoders_for(high.astype(np.int16), SAMPLE_RATE) == (warped.second, warped.decoder)
    assert warped._decoders_for(low.astype(np.int16), SAMPLE_RATE) == (warped.decoder, warped.second)
    heard = warped.recognise(high, topic="colour")
    assert "red" in heard.text.split(), heard


def test_the_recogniser_is_sure_of_clear_answers_and_takes_no_value_from_a_mumble(recogniser):
    from speech_eval import noisy

    from brain.dialogue import parse_colour
    from erazem_voice.voices import VoiceSpec, synthesise

    rng = np.random.default_rng(5)
    voice = VoiceSpec("en-us+f2", 60, 160)
    clear = recogniser.recognise(noisy(synthesise("Yes, I will marry him", voice), 30.0, rng), topic="yes_no")
    assert clear.text and clear.confidence >= 0.65, clear
    mumble = recogniser.recognise(noisy(synthesise("mmhm... hrm", voice), 20.0, rng), topic="colour")
    assert parse_colour(mumble.text) is None or mumble.confidence < 0.65, mumble


def test_a_womans_mumble_is_not_heard_sure_as_a_colour(recogniser):
    """espeak reads 'uhm... mmh' as 'oom em em aitch'; with no hesitations or letter names in the
    colour model en-us+f4's was heard sure as 'blue please' or 'blue mm um is' 9 times in 30."""
    from speech_eval import noisy

    from brain.dialogue import parse_colour
    from erazem_voice.voices import DEFAULT_VOICES, synthesise

    voice = next(v for v in DEFAULT_VOICES["woman"] if v.variant == "en-us+f4")
    sound = synthesise("uhm... mmh", voice)
    rng = np.random.default_rng(11)
    heard = [recogniser.recognise(noisy(sound, 20.0, rng), topic="colour") for _ in range(12)]
    taken = [h for h in heard if parse_colour(h.text) is not None and h.confidence >= 0.65]
    assert len(taken) <= 1, taken


def test_white_is_heard_sure_now_that_it_has_one_pronunciation(recogniser):
    """With both of the CMU dictionary's pronunciations (W AY T, HH W AY T) the lattice split
    "white"'s posterior between them and it was taken sure in 8 of these 16 answers; with one,
    in 16 (docs/speech.md)."""
    from speech_eval import noisy

    from brain.dialogue import parse_colour
    from erazem_voice.voices import DEFAULT_VOICES, synthesise
    from pybullet_bridge.people import COLOUR_TEMPLATES

    voices = [v for v in DEFAULT_VOICES["woman"] if v.variant in ("en-us+f2", "en-us+f5")]
    rng = np.random.default_rng(7)
    heard = []
    for voice in voices:
        for template in COLOUR_TEMPLATES * 2:
            sound = noisy(synthesise(template.format(colour="white", Colour="White"), voice), 20.0, rng)
            heard.append(recogniser.recognise(sound, topic="colour"))
    sure = [h for h in heard if parse_colour(h.text) == "white" and h.confidence >= 0.65]
    assert len(sure) >= 12, [(h.text, round(h.confidence, 2)) for h in heard]
