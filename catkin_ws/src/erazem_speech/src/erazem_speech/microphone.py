"""The sound card: finding an input device and opening it, with errors that say what to do.

Pure library (no rospy). Capture goes through `sounddevice` (PyPI, on the PortAudio library:
Debian's libportaudio2); it is imported only here and only when a microphone is wanted, so the
rest of the robot runs without it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


class MicrophoneError(RuntimeError):
    """No usable sound input: the library is missing or there is no input device; says which."""


@dataclass(frozen=True)
class InputDevice:
    """The sound card input to capture from: its index, name and the rate to capture at."""

    index: int
    name: str
    rate: int


def sound_library() -> Any:
    """The sounddevice module, or MicrophoneError naming what to install."""
    try:
        import sounddevice
    except ImportError as error:
        raise MicrophoneError(
            "the Python package sounddevice is not installed (requirements.txt: run `make setup`)"
        ) from error
    except OSError as error:  # sounddevice imports, but PortAudio's shared library is missing
        raise MicrophoneError(
            f"the PortAudio library is missing ({error}): install the Debian package libportaudio2"
        ) from error
    return sounddevice


def find_input_device(library: Any, wanted: str | int | None, rate: int) -> InputDevice:
    """The input device `wanted` (an index, a part of its name, or None for the default) and the
    rate to open it at (`rate` when the card takes it, else its own default rate)."""
    try:
        devices = list(library.query_devices())
    except Exception as error:  # PortAudio reports a broken audio system with its own error type
        raise MicrophoneError(f"the sound system cannot list devices: {error}") from error
    inputs = [(i, d) for i, d in enumerate(devices) if int(d.get("max_input_channels", 0)) > 0]
    if not inputs:
        raise MicrophoneError(
            "no sound input device (`arecord -l` lists the cards): plug in a microphone, "
            "or run with speech:=text or speech:=audio"
        )
    if wanted is None or wanted == "":
        default = library.default.device[0] if hasattr(library, "default") else -1
        index, info = next(((i, d) for i, d in inputs if i == default), inputs[0])
    else:
        matches = [
            (i, d) for i, d in inputs if str(wanted) == str(i) or str(wanted).lower() in d["name"].lower()
        ]
        if not matches:
            names = ", ".join(f"{i}: {d['name']}" for i, d in inputs)
            raise MicrophoneError(f"no input device {wanted!r}; the inputs are {names}")
        index, info = matches[0]
    try:
        library.check_input_settings(device=index, channels=1, dtype="int16", samplerate=rate)
        capture_rate = rate
    except Exception:  # the card does not take this rate: capture at its own, resample after
        capture_rate = int(info.get("default_samplerate", rate))
    return InputDevice(index, str(info["name"]), capture_rate)
