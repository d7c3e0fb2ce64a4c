"""The robot's voice: espeak-ng to the sound device, or one WAV file per sentence.

Pure library (no rospy): nodes/greeter.py wires it to /greeter/say. Headless
machines (CI, `make run`) have no sound device, so each sentence goes to
`NNN_<slug>.wav` (erazem_voice.files) in the run folder instead, which also leaves a record of what
the robot said (docs/contract.md, people and speech).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

from erazem_voice.files import next_index, wav_name

SINKS = ("auto", "device", "wav")
_WAV_HEADER_BYTES = 44


class VoiceError(RuntimeError):
    """espeak-ng is missing or failed; the message says which and what to do."""


def espeak_command(
    text: str,
    wav_path: Path | None = None,
    binary: str = "espeak-ng",
    voice: str = "en",
    speed_wpm: int = 160,
) -> list[str]:
    """The espeak-ng argument list; with wav_path it writes that file instead of playing the sentence.

    '--' ends the options, so a sentence that starts with '-' is spoken, not parsed as an option.
    """
    command = [binary, "-v", voice, "-s", str(int(speed_wpm))]
    if wav_path is not None:
        command += ["-w", str(wav_path)]
    return [*command, "--", text]


def sound_device_available(snd_dir: Path = Path("/dev/snd")) -> bool:
    """True when ALSA has a playback PCM device (/dev/snd/pcmC*D*p), as `aplay -l` would list."""
    return snd_dir.is_dir() and any(snd_dir.glob("pcmC*D*p"))


def choose_sink(requested: str, device_available: bool) -> str:
    """'device' or 'wav': 'auto' plays on the sound device when there is one, else writes files."""
    if requested not in SINKS:
        raise ValueError(f"sink must be one of {SINKS}, not {requested!r}")
    if requested == "auto":
        return "device" if device_available else "wav"
    return requested


def default_output_dir(environ: dict[str, str] | None = None) -> Path:
    """$ROS_HOME/greeter when ROS_HOME is set, else a 'erazem_greeter' folder in the temp dir."""
    env = os.environ if environ is None else environ
    ros_home = env.get("ROS_HOME")
    if ros_home:
        return Path(ros_home) / "greeter"
    return Path(tempfile.gettempdir()) / "erazem_greeter"


@dataclass(frozen=True)
class VoiceConfig:
    """How the robot speaks (config/greeter.yaml documents each)."""

    sink: str = "auto"
    output_dir: Path | None = None
    binary: str = "espeak-ng"
    voice: str = "en"
    speed_wpm: int = 160
    timeout_s: float = 20.0


@dataclass(frozen=True)
class GreeterConfig:
    """The greeter node's parameters, as config/greeter.yaml names them."""

    topic: str = "/greeter/say"
    sink: str = "auto"
    output_dir: str = ""  # empty: default_output_dir()
    binary: str = "espeak-ng"
    voice: str = "en"
    speed_wpm: int = 160
    espeak_timeout_s: float = 20.0
    queue_size: int = 20

    def voice_config(self, default_dir: Path) -> VoiceConfig:
        """The voice these parameters ask for; `default_dir` when no output_dir is set."""
        out = Path(self.output_dir.strip()).expanduser() if self.output_dir.strip() else default_dir
        return VoiceConfig(self.sink, out, self.binary, self.voice, self.speed_wpm, self.espeak_timeout_s)


class Voice:
    """Speaks sentences one at a time with espeak-ng, to the device or to numbered WAV files."""

    def __init__(self, config: VoiceConfig, device_available: bool | None = None):
        self.config = config
        available = sound_device_available() if device_available is None else device_available
        self.sink = choose_sink(config.sink, available)
        self.output_dir = config.output_dir or default_output_dir()
        self.binary_path = shutil.which(config.binary)
        self._index = next_index(self.output_dir) if self.sink == "wav" else 1

    def problem(self) -> str | None:
        """Why this voice cannot speak (the binary is missing), or None when it can."""
        if self.binary_path is None:
            return (
                f"'{self.config.binary}' was not found on PATH: the robot cannot speak "
                "(install the Debian package espeak-ng, or run `make setup`); sentences are only logged"
            )
        return None

    def speak(self, text: str) -> Path | None:
        """Say one sentence; returns the WAV file written, or None when it was played on the device."""
        problem = self.problem()
        if problem is not None:
            raise VoiceError(problem)
        wav_path = None
        if self.sink == "wav":
            self.output_dir.mkdir(parents=True, exist_ok=True)
            wav_path = self.output_dir / wav_name(self._index, text)
            self._index += 1
        command = espeak_command(
            text, wav_path, str(self.binary_path), self.config.voice, self.config.speed_wpm
        )
        name = self.config.binary
        try:
            result = subprocess.run(command, capture_output=True, text=True, timeout=self.config.timeout_s)
        except subprocess.TimeoutExpired as error:
            raise VoiceError(f"{name} took longer than {self.config.timeout_s} s for {text!r}") from error
        message = result.stderr.strip() or "no message"
        if result.returncode != 0:
            raise VoiceError(f"{name} exited {result.returncode} for {text!r}: {message}")
        # espeak-ng exits 0 even when it cannot write the file, so the file itself is checked.
        if wav_path is not None and (not wav_path.is_file() or wav_path.stat().st_size <= _WAV_HEADER_BYTES):
            raise VoiceError(f"{name} wrote no audio to {wav_path} for {text!r}: {message}")
        return wav_path
