"""Sound maths of erazem_voice.audio: resampling, WAV files, active level, noise and mixing at an SNR."""

import math

import numpy as np
import pytest

from erazem_voice.audio import (
    SAMPLE_RATE,
    AudioError,
    active_power,
    check_audio,
    mix_at_snr,
    pink_noise,
    power,
    read_wav,
    resample,
    room_noise,
    snr_db,
    to_int16,
    write_wav,
)


def tone(seconds: float, hz: float = 440.0, amplitude: float = 8000.0, rate: int = SAMPLE_RATE) -> np.ndarray:
    t = np.arange(int(seconds * rate)) / rate
    return amplitude * np.sin(2 * math.pi * hz * t)


def test_power_of_a_sine_is_half_its_amplitude_squared():
    assert power(tone(1.0, amplitude=1000.0)) == pytest.approx(500_000.0, rel=1e-3)
    assert power(np.zeros(0)) == 0.0


def test_active_power_ignores_the_silence_around_speech():
    speech = np.concatenate([np.zeros(SAMPLE_RATE), tone(0.5, amplitude=1000.0), np.zeros(SAMPLE_RATE)])
    assert active_power(speech) == pytest.approx(500_000.0, rel=0.02)
    assert power(speech) == pytest.approx(100_000.0, rel=0.02)  # a fifth of the time is sound
    assert active_power(np.zeros(1000)) == 0.0


@pytest.mark.parametrize("snr", [30.0, 20.0, 10.0, 0.0, -5.0])
def test_mixing_reaches_the_asked_snr(snr):
    rng = np.random.default_rng(3)
    speech = tone(1.0)
    noise = room_noise(len(speech) + 8000, rng)
    mixed = mix_at_snr(speech, noise, snr, lead_s=0.25)
    assert len(mixed) == len(noise)
    start = int(0.25 * SAMPLE_RATE)
    added_noise = mixed.copy()
    added_noise[start : start + len(speech)] -= speech
    assert snr_db(speech, added_noise) == pytest.approx(snr, abs=1e-6)
    # the noise before the speech is the scaled noise only
    assert np.allclose(mixed[:start], added_noise[:start])


def test_mixing_rejects_what_cannot_be_mixed():
    rng = np.random.default_rng(0)
    with pytest.raises(AudioError, match="empty or silent"):
        mix_at_snr(np.zeros(100), room_noise(200, rng), 20.0)
    with pytest.raises(AudioError, match="too short"):
        mix_at_snr(tone(1.0), room_noise(100, rng), 20.0)
    with pytest.raises(AudioError, match="silent"):
        mix_at_snr(tone(0.1), np.zeros(SAMPLE_RATE), 20.0)


def test_pink_noise_has_unit_power_and_falls_3_db_an_octave():
    x = pink_noise(2**17, np.random.default_rng(1))
    assert power(x) == pytest.approx(1.0, rel=1e-6)
    spectrum = np.abs(np.fft.rfft(x)) ** 2
    freqs = np.fft.rfftfreq(len(x), 1 / SAMPLE_RATE)

    def band(lo):
        return spectrum[(freqs >= lo) & (freqs < 2 * lo)].mean()

    for lo in (100.0, 400.0, 1600.0):
        assert 10 * math.log10(band(lo) / band(2 * lo)) == pytest.approx(3.0, abs=0.6)


def test_room_noise_hum_takes_its_share_of_the_power():
    rng = np.random.default_rng(2)
    x = room_noise(SAMPLE_RATE * 4, rng, hum_share=0.3)
    assert power(x) == pytest.approx(1.0, rel=0.05)
    spectrum = np.abs(np.fft.rfft(x)) ** 2
    freqs = np.fft.rfftfreq(len(x), 1 / SAMPLE_RATE)
    hum = sum(spectrum[np.abs(freqs - 50.0 * k) < 0.5].sum() for k in range(1, 6))
    assert hum / spectrum.sum() == pytest.approx(0.3, abs=0.03)
    with pytest.raises(AudioError):
        room_noise(100, rng, hum_share=1.0)


def test_resampling_keeps_a_tone_and_the_duration():
    x = tone(1.0, hz=1000.0, rate=22050)
    y = resample(x, 22050)
    assert len(y) == SAMPLE_RATE
    peak = np.fft.rfftfreq(len(y), 1 / SAMPLE_RATE)[np.argmax(np.abs(np.fft.rfft(y)))]
    assert peak == pytest.approx(1000.0, abs=1.0)
    assert resample(x, 16000, 16000) is not None
    with pytest.raises(AudioError):
        resample(x, 0)


def test_int16_clips_and_wav_round_trips(tmp_path):
    samples = to_int16(np.array([0.4, -0.6, 40000.0, -40000.0, 123.0]))
    assert samples.tolist() == [0, -1, 32767, -32768, 123]
    path = write_wav(tmp_path / "sub" / "a.wav", samples)
    back, rate = read_wav(path)
    assert rate == SAMPLE_RATE and back.tolist() == samples.tolist()


def test_check_audio_names_the_problem():
    check_audio(np.zeros(SAMPLE_RATE, dtype=np.int16), SAMPLE_RATE)
    with pytest.raises(AudioError, match="sample rate 8000 Hz"):
        check_audio(np.zeros(8000, dtype=np.int16), 8000)
    with pytest.raises(AudioError, match="too short"):
        check_audio(np.zeros(0, dtype=np.int16), SAMPLE_RATE)
