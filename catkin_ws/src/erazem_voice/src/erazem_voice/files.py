"""Numbered WAV file names: what the robot said and what the people said, one file per sentence.

Pure library (no rospy). The greeter (brain.voice) and the simulator's people_voice node both
write `NNN_<slug>.wav` into a run's speech folder; numbering continues after the files already
there, so a respawned node never overwrites one.
"""

from __future__ import annotations

import re
from pathlib import Path

_NUMBERED_WAV = re.compile(r"^(\d{3,})_.*\.wav$")


def slugify(text: str, max_length: int = 40) -> str:
    """A file-name-safe lower-case summary of a sentence: 'Do you like her?' -> 'do_you_like_her'."""
    slug = re.sub(r"[^a-z0-9]+", "_", text.lower()).strip("_")
    slug = slug[:max_length].rstrip("_")
    return slug or "sentence"


def wav_name(index: int, text: str) -> str:
    """The WAV file name of the index-th sentence (from 1): '001_do_you_like_her.wav'."""
    if index < 1:
        raise ValueError(f"sentence numbers start at 1, not {index}")
    return f"{index:03d}_{slugify(text)}.wav"


def next_index(directory: Path) -> int:
    """The number after the highest NNN_*.wav already in the directory, so a restart never overwrites."""
    if not directory.is_dir():
        return 1
    numbers = [int(m.group(1)) for p in directory.iterdir() if (m := _NUMBERED_WAV.match(p.name))]
    return max(numbers, default=0) + 1
