"""The simulated people speak: a person's answer as 16 kHz int16 sound in room noise.

Pure library (no rospy): pybullet_bridge's nodes/people_voice.py feeds it the simulator's `answered`
events. Each person has a voice (erazem_voice.voices.voice_for); the room adds pink noise with
a mains hum at `snr_db` (erazem_voice.audio.mix_at_snr) and `pad_s` of noise before and after,
the way a microphone hears an answer between silences.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from erazem_voice.audio import SAMPLE_RATE, mix_at_snr, room_noise, to_int16
from erazem_voice.voices import DEFAULT_VOICES, VoiceSpec, synthesise, voice_for


@dataclass(frozen=True)
class RoomConfig:
    """The room's noise (pybullet_bridge/config/people_voice.yaml documents each)."""

    snr_db: float = 20.0
    pad_s: float = 0.3
    hum_share: float = 0.1
    hum_hz: float = 50.0

    def __post_init__(self) -> None:
        if self.pad_s < 0.0:
            raise ValueError(f"pad_s must be >= 0, not {self.pad_s}")


def parse_voices(table: Mapping[str, Sequence[Mapping]]) -> dict[str, tuple[VoiceSpec, ...]]:
    """Voices per role from the YAML form {role: [{variant, pitch, speed_wpm}, ...]}."""
    voices = {role: tuple(VoiceSpec.from_dict(v) for v in specs) for role, specs in table.items()}
    empty = [role for role, specs in voices.items() if not specs]
    if empty:
        raise ValueError(f"no voice for role(s) {', '.join(empty)}")
    return voices


class PeopleVoices:
    """Turns (person id, text) into what the robot's microphone hears."""

    def __init__(
        self,
        roles: Mapping[str, str],
        voices: Mapping[str, Sequence[VoiceSpec]] = DEFAULT_VOICES,
        room: RoomConfig | None = None,
        seed: int = 1,
        binary: str = "espeak-ng",
    ):
        self.roles = dict(roles)
        self.voices = dict(voices)
        self.room = room or RoomConfig()
        self.rng = np.random.default_rng(seed)
        self.binary = binary

    def voice(self, person_id: str) -> VoiceSpec:
        """The voice of a person (an unknown id gets a voice of the role 'unknown', or the fallback)."""
        return voice_for(person_id, self.roles.get(person_id, "unknown"), self.voices)

    def clean(self, person_id: str, text: str) -> np.ndarray:
        """The sentence in the person's voice, without noise (float64, int16 scale)."""
        return synthesise(text, self.voice(person_id), self.binary, SAMPLE_RATE)

    def utterance(self, person_id: str, text: str) -> np.ndarray:
        """The sentence in the person's voice inside room noise, as int16 samples at 16 kHz."""
        speech = self.clean(person_id, text)
        pad = int(round(self.room.pad_s * SAMPLE_RATE))
        noise = room_noise(
            len(speech) + 2 * pad, self.rng, SAMPLE_RATE, self.room.hum_hz, self.room.hum_share
        )
        return to_int16(mix_at_snr(speech, noise, self.room.snr_db, SAMPLE_RATE, lead_s=self.room.pad_s))
