"""Cutting a microphone's endless sound into utterances, one per answer.

Pure library (no rospy, no sound card): nodes/microphone.py feeds it the blocks a sound card
delivers; tests feed it synthesised speech the same way. Each 20 ms frame's power is compared
with the room's noise floor, which follows the quietest frames slowly: an utterance starts after
`start_s` of frames `start_db` above the floor, ends after `end_s` below `end_db` above it (the
pause after an answer), and goes out with `pad_s` of the sound before and after it, the way the
simulator's people_voice pads an answer. An utterance longer than `max_s` is cut there.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from erazem_voice.audio import FRAME_S, SAMPLE_RATE, to_int16


@dataclass(frozen=True)
class SegmenterConfig:
    """When sound is speech (config/microphone.yaml documents each)."""

    start_db: float = 12.0
    end_db: float = 6.0
    start_s: float = 0.1
    end_s: float = 0.6
    pad_s: float = 0.3
    max_s: float = 10.0
    floor_rise_db_per_s: float = 3.0  # how fast the noise floor may rise (it falls at once)

    def __post_init__(self) -> None:
        if not self.start_db >= self.end_db > 0.0:
            raise ValueError(f"need start_db >= end_db > 0, got {self.start_db} and {self.end_db}")
        if min(self.start_s, self.end_s, self.pad_s) < 0.0 or self.max_s <= self.start_s:
            raise ValueError("start_s, end_s and pad_s must be >= 0 and max_s above start_s")


class Segmenter:
    """Feed blocks of 16 kHz mono samples; get back the utterances that ended in them."""

    def __init__(self, config: SegmenterConfig | None = None, rate: int = SAMPLE_RATE):
        self.config = config or SegmenterConfig()
        self.rate = rate
        self.frame = int(round(FRAME_S * rate))
        self.floor: float | None = None  # the room's noise power (int16 scale); the first frame's
        self._rest = np.zeros(0)
        self._before: deque[np.ndarray] = deque(maxlen=max(1, int(round(self.config.pad_s / FRAME_S))))
        self._speech: list[np.ndarray] = []
        self._loud = 0  # consecutive loud frames while waiting for speech
        self._quiet = 0  # consecutive quiet frames while in speech

    @property
    def in_speech(self) -> bool:
        """True while an utterance is being collected."""
        return bool(self._speech)

    def feed(self, samples: np.ndarray) -> list[np.ndarray]:
        """The utterances (int16) that ended within these samples (int16 or int16-scale floats)."""
        x = np.concatenate([self._rest, np.asarray(samples, dtype=np.float64).ravel()])
        whole = len(x) // self.frame * self.frame
        self._rest = x[whole:]
        done = []
        for frame in x[:whole].reshape(-1, self.frame):
            utterance = self._step(frame)
            if utterance is not None:
                done.append(utterance)
        return done

    def flush(self) -> list[np.ndarray]:
        """The utterance in progress, if any (the sound ended mid-sentence)."""
        if not self._speech:
            return []
        return [self._finish()]

    def _step(self, frame: np.ndarray) -> np.ndarray | None:
        cfg = self.config
        power = float(np.mean(frame * frame)) + 1e-9
        if self.floor is None:
            self.floor = power
        level_db = 10.0 * math.log10(power / self.floor)
        if not self._speech:
            self._follow_floor(power)
            self._before.append(frame)
            self._loud = self._loud + 1 if level_db >= cfg.start_db else 0
            if self._loud * FRAME_S >= cfg.start_s:
                self._speech = list(self._before)
                self._quiet = 0
            return None
        self._speech.append(frame)
        self._quiet = self._quiet + 1 if level_db < cfg.end_db else 0
        pad_frames = int(round(cfg.pad_s / FRAME_S))
        if self._quiet * FRAME_S >= max(cfg.end_s, cfg.pad_s) or len(self._speech) * FRAME_S >= cfg.max_s:
            keep = len(self._speech) - max(0, self._quiet - pad_frames)
            self._speech = self._speech[:keep]
            return self._finish()
        return None

    def _follow_floor(self, power: float) -> None:
        rise = 10.0 ** (self.config.floor_rise_db_per_s * FRAME_S / 10.0)
        self.floor = min(power, (self.floor or power) * rise)

    def _finish(self) -> np.ndarray:
        utterance = to_int16(np.concatenate(self._speech))
        self._speech, self._loud, self._quiet = [], 0, 0
        self._before.clear()
        return utterance
