"""The simulated people's voices: espeak-ng with a voice per person, at 16 kHz.

Pure library (no rospy). A voice is an espeak-ng variant (`en-us+f3`), a pitch
(0-99) and a speed (words per minute); each person gets one from their role's
list (pybullet_bridge/config/people_voice.yaml), picked by a stable hash of their id, so a
person always sounds the same and two people of a role usually differ.
"""

from __future__ import annotations

import shutil
import subprocess
import wave
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from erazem_voice.audio import SAMPLE_RATE, AudioError, read_wav_bytes, resample


class SynthesisError(RuntimeError):
    """espeak-ng is missing, failed or produced no sound; the message says which."""


@dataclass(frozen=True)
class VoiceSpec:
    """One espeak-ng voice: variant (-v), pitch (-p, 0-99), speed (-s, words per minute)."""

    variant: str = "en-us"
    pitch: int = 50
    speed_wpm: int = 160

    def __post_init__(self) -> None:
        if not 0 <= self.pitch <= 99:
            raise ValueError(f"espeak-ng pitch must be 0-99, not {self.pitch}")
        if not 80 <= self.speed_wpm <= 450:
            raise ValueError(f"espeak-ng speed must be 80-450 words per minute, not {self.speed_wpm}")

    @classmethod
    def from_dict(cls, values: Mapping) -> VoiceSpec:
        return cls(
            variant=str(values.get("variant", "en-us")),
            pitch=int(values.get("pitch", 50)),
            speed_wpm=int(values.get("speed_wpm", 160)),
        )


DEFAULT_VOICES: dict[str, tuple[VoiceSpec, ...]] = {
    "gargamel": (VoiceSpec("en-us+m3", 30, 150),),
    "woman": (
        VoiceSpec("en-us+f2", 60, 160),
        VoiceSpec("en-us+f3", 70, 165),
        VoiceSpec("en-us+f4", 55, 155),
        VoiceSpec("en-us+f1", 65, 170),
        VoiceSpec("en-us+f5", 50, 160),
    ),
}
FALLBACK_VOICE = VoiceSpec("en-us", 50, 160)


def voice_for(
    person_id: str, role: str, voices: Mapping[str, Sequence[VoiceSpec]] = DEFAULT_VOICES
) -> VoiceSpec:
    """The voice of a person: their role's list indexed by a stable hash (crc32) of their id."""
    choices = list(voices.get(role, ())) or [FALLBACK_VOICE]
    return choices[zlib.crc32(person_id.encode()) % len(choices)]


def espeak_command(text: str, voice: VoiceSpec, binary: str = "espeak-ng") -> list[str]:
    """espeak-ng arguments that write the sentence as WAV to stdout ('--' so '-' text is spoken)."""
    return [
        binary,
        "-v",
        voice.variant,
        "-p",
        str(voice.pitch),
        "-s",
        str(voice.speed_wpm),
        "--stdout",
        "--",
        text,
    ]


def synthesise(
    text: str, voice: VoiceSpec, binary: str = "espeak-ng", rate: int = SAMPLE_RATE, timeout_s: float = 20.0
) -> np.ndarray:
    """The sentence spoken by espeak-ng, as float64 samples (int16 scale) at `rate` Hz."""
    path = shutil.which(binary)
    if path is None:
        raise SynthesisError(f"'{binary}' was not found on PATH (install the Debian package espeak-ng)")
    try:
        result = subprocess.run(espeak_command(text, voice, path), capture_output=True, timeout=timeout_s)
    except subprocess.TimeoutExpired as error:
        raise SynthesisError(f"{binary} took longer than {timeout_s} s for {text!r}") from error
    if result.returncode != 0:
        message = result.stderr.decode(errors="replace").strip() or "no message"
        raise SynthesisError(f"{binary} exited {result.returncode} for {text!r}: {message}")
    try:
        samples, source_rate = read_wav_bytes(result.stdout)
    except (AudioError, EOFError, wave.Error) as error:
        raise SynthesisError(f"{binary} wrote no readable WAV for {text!r}: {error}") from error
    if samples.size == 0:
        raise SynthesisError(f"{binary} produced no sound for {text!r} (voice {voice.variant})")
    return resample(samples, source_rate, rate)
