"""The utterance pitch that picks the warped decoder first (erazem_speech.pitch)."""

import numpy as np
import pytest

from erazem_speech.pitch import median_pitch_hz
from erazem_voice.voices import DEFAULT_VOICES, synthesise

RATE = 16000


def voiced(f0: float, seconds: float = 1.0, seed: int = 0) -> np.ndarray:
    """A vowel-like sound: five harmonics of `f0`, in syllables, with a little noise."""
    t = np.arange(int(seconds * RATE)) / RATE
    tone = sum(np.sin(2 * np.pi * k * f0 * t) / k for k in range(1, 6))
    syllables = 0.5 + 0.5 * np.sin(2 * np.pi * 3.0 * t) ** 2
    return 8000 * tone * syllables + np.random.default_rng(seed).normal(0, 100, t.size)


@pytest.mark.parametrize("f0", [90.0, 140.0, 210.0, 300.0])
def test_the_pitch_of_a_harmonic_sound_is_found_within_3_percent(f0):
    assert median_pitch_hz(voiced(f0), RATE) == pytest.approx(f0, rel=0.03)


def test_noise_and_silence_have_no_pitch():
    rng = np.random.default_rng(1)
    assert median_pitch_hz(rng.normal(0, 3000, RATE), RATE) is None
    assert median_pitch_hz(np.zeros(RATE), RATE) is None
    assert median_pitch_hz(np.zeros(10), RATE) is None


def test_the_simulated_women_speak_above_160_hz_and_gargamel_below_120():
    """espeak-ng's voices as the simulator uses them: the warp's threshold lies between."""
    gargamel = median_pitch_hz(synthesise("Women with long hair", DEFAULT_VOICES["gargamel"][0]), RATE)
    women = [median_pitch_hz(synthesise("I like red the most", v), RATE) for v in DEFAULT_VOICES["woman"]]
    assert gargamel < 120.0 and min(women) > 160.0, (gargamel, women)
