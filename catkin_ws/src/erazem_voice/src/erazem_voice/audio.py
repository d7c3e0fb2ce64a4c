"""16 kHz mono int16 sound: resampling, WAV files, signal levels and mixing at an SNR.

Pure library (no rospy). The signal-to-noise ratio is defined on the *active*
speech level: the mean power of the utterance's 20 ms frames that lie within
`ACTIVE_RANGE_DB` of its loudest frame (a simplified ITU-T P.56 active level), so
the silence espeak-ng leaves around a sentence does not lower the speech level.
"""

from __future__ import annotations

import io
import math
import wave
from pathlib import Path

import numpy as np
from scipy.signal import lfilter, resample_poly

SAMPLE_RATE = 16000
FRAME_S = 0.02
ACTIVE_RANGE_DB = 30.0
INT16_MAX = 32767


class AudioError(ValueError):
    """A sound that cannot be used: empty, the wrong rate, not finite; the message says which."""


def resample(samples: np.ndarray, rate: int, target: int = SAMPLE_RATE) -> np.ndarray:
    """float64 samples at `target` Hz from samples at `rate` Hz (polyphase, anti-aliased)."""
    x = np.asarray(samples, dtype=np.float64)
    if rate <= 0 or target <= 0:
        raise AudioError(f"sample rates must be positive, got {rate} -> {target}")
    if rate == target:
        return x
    g = math.gcd(int(rate), int(target))
    return resample_poly(x, int(target) // g, int(rate) // g)


def to_int16(samples: np.ndarray) -> np.ndarray:
    """Round and clip float samples (int16 scale) to int16."""
    return np.clip(np.rint(np.asarray(samples, dtype=np.float64)), -32768, INT16_MAX).astype(np.int16)


def read_wav_bytes(data: bytes) -> tuple[np.ndarray, int]:
    """(float64 mono samples on the int16 scale, sample rate) of a 16-bit PCM WAV file's bytes."""
    with wave.open(io.BytesIO(data)) as wav:
        if wav.getsampwidth() != 2:
            raise AudioError(f"only 16-bit PCM WAV is read, this one has {8 * wav.getsampwidth()} bits")
        rate, channels = wav.getframerate(), wav.getnchannels()
        x = np.frombuffer(wav.readframes(wav.getnframes()), dtype="<i2").astype(np.float64)
    if channels > 1:
        x = x.reshape(-1, channels).mean(axis=1)
    return x, rate


def write_wav(path: Path, samples: np.ndarray, rate: int = SAMPLE_RATE) -> Path:
    """Write int16 mono samples as a WAV file (folders made as needed); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with wave.open(str(path), "wb") as wav:
        wav.setnchannels(1)
        wav.setsampwidth(2)
        wav.setframerate(int(rate))
        wav.writeframes(to_int16(samples).astype("<i2").tobytes())
    return path


def read_wav(path: Path) -> tuple[np.ndarray, int]:
    """(samples, rate) of a 16-bit PCM WAV file."""
    return read_wav_bytes(Path(path).read_bytes())


def power(samples: np.ndarray) -> float:
    """Mean square of the samples (0 for none)."""
    x = np.asarray(samples, dtype=np.float64)
    return float(np.mean(x * x)) if x.size else 0.0


def active_power(samples: np.ndarray, rate: int = SAMPLE_RATE, range_db: float = ACTIVE_RANGE_DB) -> float:
    """Mean power of the frames within `range_db` of the loudest frame (0 for silence)."""
    x = np.asarray(samples, dtype=np.float64)
    n = max(1, int(round(FRAME_S * rate)))
    frames = x[: len(x) // n * n].reshape(-1, n) if len(x) >= n else x.reshape(1, -1)
    energies = np.mean(frames * frames, axis=1) if frames.size else np.zeros(0)
    if energies.size == 0 or energies.max() <= 0.0:
        return 0.0
    active = energies >= energies.max() * 10.0 ** (-range_db / 10.0)
    return float(energies[active].mean())


def snr_db(speech: np.ndarray, noise: np.ndarray, rate: int = SAMPLE_RATE) -> float:
    """Active speech level over mean noise power, in dB."""
    p_noise = power(noise)
    if p_noise <= 0.0:
        return math.inf
    return 10.0 * math.log10(active_power(speech, rate) / p_noise)


def pink_noise(n: int, rng: np.random.Generator) -> np.ndarray:
    """n samples of unit-power pink (1/f) noise (J. O. Smith's 3-pole 1/f filter on white noise)."""
    white = rng.standard_normal(n + 2000)
    b = [0.049922035, -0.095993537, 0.050612699, -0.004408786]
    a = [1.0, -2.494956002, 2.017265875, -0.522189400]
    pink = lfilter(b, a, white)[2000:]
    return pink / math.sqrt(power(pink)) if n else pink


def room_noise(
    n: int, rng: np.random.Generator, rate: int = SAMPLE_RATE, hum_hz: float = 50.0, hum_share: float = 0.1
) -> np.ndarray:
    """n samples of unit-power room noise: pink noise plus a mains hum (its harmonics up to 250 Hz).

    `hum_share` is the hum's share of the noise power (0 = pink noise only).
    """
    if not 0.0 <= hum_share < 1.0:
        raise AudioError(f"hum_share must be in [0, 1), got {hum_share}")
    noise = pink_noise(n, rng) * math.sqrt(1.0 - hum_share)
    if hum_share > 0.0 and n:
        t = np.arange(n) / rate
        phase = rng.uniform(0.0, 2.0 * math.pi, size=5)
        hum = sum(np.sin(2 * math.pi * hum_hz * k * t + phase[k - 1]) / k for k in range(1, 6))
        noise = noise + hum / math.sqrt(power(hum)) * math.sqrt(hum_share)
    return noise


def mix_at_snr(
    speech: np.ndarray,
    noise: np.ndarray,
    snr: float,
    rate: int = SAMPLE_RATE,
    lead_s: float = 0.0,
) -> np.ndarray:
    """speech (placed `lead_s` into the noise) + noise scaled so that snr_db(speech, noise) == snr.

    The noise must be at least as long as the speech plus the lead; the result has the noise's
    length, as float64 on the int16 scale (not clipped: `to_int16` clips).
    """
    speech = np.asarray(speech, dtype=np.float64)
    noise = np.asarray(noise, dtype=np.float64)
    start = int(round(lead_s * rate))
    if speech.size == 0 or active_power(speech, rate) <= 0.0:
        raise AudioError("the speech is empty or silent: nothing to mix")
    if start < 0 or start + speech.size > noise.size:
        raise AudioError(f"noise of {noise.size} samples is too short for {speech.size} at offset {start}")
    p_noise = power(noise)
    if p_noise <= 0.0:
        raise AudioError("the noise is silent: it cannot be scaled to an SNR")
    scale = math.sqrt(active_power(speech, rate) / (p_noise * 10.0 ** (snr / 10.0)))
    mixed = noise * scale
    mixed[start : start + speech.size] += speech
    return mixed


def check_audio(samples: np.ndarray, rate: int, expected_rate: int = SAMPLE_RATE, min_s: float = 0.1) -> None:
    """Raise AudioError naming the problem when a heard sound cannot be recognised."""
    if rate != expected_rate:
        raise AudioError(f"sample rate {rate} Hz, the recogniser needs {expected_rate} Hz")
    if len(samples) < min_s * rate:
        raise AudioError(f"{len(samples)} samples ({len(samples) / max(rate, 1):.3f} s) is too short")
