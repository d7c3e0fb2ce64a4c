"""The simulated people's voices: espeak-ng commands, a voice per person, utterances in room noise."""

import shutil

import numpy as np
import pytest

from erazem_voice.audio import SAMPLE_RATE, active_power, power
from erazem_voice.voices import (
    DEFAULT_VOICES,
    FALLBACK_VOICE,
    SynthesisError,
    VoiceSpec,
    espeak_command,
    synthesise,
    voice_for,
)
from pybullet_bridge.speaker import PeopleVoices, RoomConfig, parse_voices

needs_espeak = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng not installed")


def test_espeak_command_ends_options_before_the_text():
    command = espeak_command("-no", VoiceSpec("en-us+f3", 70, 165))
    assert command == ["espeak-ng", "-v", "en-us+f3", "-p", "70", "-s", "165", "--stdout", "--", "-no"]


def test_voice_spec_checks_its_ranges():
    with pytest.raises(ValueError, match="pitch"):
        VoiceSpec(pitch=120)
    with pytest.raises(ValueError, match="speed"):
        VoiceSpec(speed_wpm=20)
    assert VoiceSpec.from_dict({"variant": "en-us+m3", "pitch": 30}) == VoiceSpec("en-us+m3", 30, 160)


def test_a_person_always_gets_the_same_voice_and_women_differ():
    assert voice_for("gargamel", "gargamel") == DEFAULT_VOICES["gargamel"][0]
    assert voice_for("woman_1", "woman") == voice_for("woman_1", "woman")
    women = {voice_for(f"woman_{i}", "woman") for i in range(1, 8)}
    assert len(women) >= 3
    assert voice_for("x", "stranger") == FALLBACK_VOICE


def test_voices_from_yaml_and_an_empty_role_is_an_error():
    voices = parse_voices({"woman": [{"variant": "en-us+f1", "pitch": 60, "speed_wpm": 150}]})
    assert voices["woman"] == (VoiceSpec("en-us+f1", 60, 150),)
    with pytest.raises(ValueError, match="woman"):
        parse_voices({"woman": []})


@needs_espeak
def test_synthesis_gives_16_khz_sound_of_the_sentences_length():
    short = synthesise("Yes", DEFAULT_VOICES["woman"][0])
    long = synthesise("I like women with long dark hair", DEFAULT_VOICES["gargamel"][0])
    assert 0.2 < len(short) / SAMPLE_RATE < len(long) / SAMPLE_RATE < 5.0
    assert active_power(long) > 1e4


def test_a_missing_binary_is_a_synthesis_error():
    with pytest.raises(SynthesisError, match="not found"):
        synthesise("Yes", FALLBACK_VOICE, binary="no-such-espeak")


@needs_espeak
def test_an_utterance_is_speech_in_noise_at_the_room_snr():
    voices = PeopleVoices({"gargamel": "gargamel"}, room=RoomConfig(snr_db=10.0, pad_s=0.5), seed=3)
    clean = voices.clean("gargamel", "Dark hair, long please")
    heard = voices.utterance("gargamel", "Dark hair, long please")
    assert heard.dtype == np.int16 and len(heard) == len(clean) + SAMPLE_RATE
    lead = heard[: SAMPLE_RATE // 2].astype(float)
    snr = 10 * np.log10(active_power(clean) / power(lead))
    assert snr == pytest.approx(10.0, abs=1.5)  # the lead is noise alone (the hum's phase varies)
