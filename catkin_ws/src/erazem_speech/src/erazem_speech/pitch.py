"""The speaker's pitch (fundamental frequency) of one utterance, for vocal-tract normalisation.

High voices (most women's, children's) have short vocal tracts: their formants sit higher than
the adult speech the acoustic model learnt, and a frequency warp of the front end brings them
back. The pitch is a cheap stand-in for the tract's length: the median, over the loudest frames,
of the shortest lag that matches each frame with itself nearly as well as the best one
(normalised autocorrelation; a period's multiples match as well), between `min_hz` and `max_hz`.
"""

from __future__ import annotations

import numpy as np

FRAME_S = 0.04
LOUDEST_SHARE = 0.4  # the loudest frames are the voiced ones (vowels)
MIN_PERIODICITY = 0.5  # a frame's best normalised autocorrelation, below which it is not voiced
OCTAVE_TOLERANCE = 0.85  # the shortest lag matching this share of the best is the period


def median_pitch_hz(
    samples: np.ndarray, rate: int, min_hz: float = 60.0, max_hz: float = 400.0
) -> float | None:
    """The utterance's median pitch in Hz, or None when too few frames are voiced."""
    x = np.asarray(samples, dtype=float)
    n = int(FRAME_S * rate)
    frames = x[: len(x) // n * n].reshape(-1, n)
    if len(frames) == 0:
        return None
    energy = (frames**2).sum(axis=1)
    loud = frames[energy >= np.quantile(energy, 1.0 - LOUDEST_SHARE)]
    low, high = int(rate / max_hz), min(int(rate / min_hz), n - 1)
    pitches = []
    for frame in loud:
        frame = frame - frame.mean()
        spectrum = np.fft.rfft(frame, 2 * n)
        auto = np.fft.irfft(spectrum * np.conj(spectrum))[:n]
        if auto[0] <= 0.0:
            continue
        auto = auto / (auto[0] * (n - np.arange(n)) / n)  # unbiased, 1 at lag 0
        window = auto[low : high + 1]
        best = float(window.max())
        if best < MIN_PERIODICITY:
            continue
        # a period's multiples match as well as the period itself: the shortest lag near the best
        lag = low + int(np.argmax(window >= OCTAVE_TOLERANCE * best))
        while lag + 1 <= high and auto[lag + 1] > auto[lag]:
            lag += 1
        pitches.append(rate / lag)
    return float(np.median(pitches)) if len(pitches) >= 3 else None
