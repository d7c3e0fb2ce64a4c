"""Colour samples of the simulator's rings and wells, and training the classifier on them.

`make models-colours` (`bench/colour_samples.py`) renders generated worlds in
the simulator and saves, for each view of a ring or well, the mean colour of
its pixels here (`models/colour_samples.npz`); this module holds what needs no
simulator: the sample set, its file, the pixel masks of an object of known
geometry, and fitting the classifier chosen in config/colour.yaml.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from erazem_colour.classifier import DEFAULT_CONFIG_PATH, MIN_FEATURE_SD, PACKAGE_DIR, ColourClassifier

SAMPLES_PATH = PACKAGE_DIR / "models" / "colour_samples.npz"
FIELDS = ("rgb", "labels", "kinds", "distances", "seeds")


@dataclass
class SampleSet:
    """Mean colours with their labels, object kind (ring/cylinder), viewing distance and world seed."""

    rgb: np.ndarray
    labels: np.ndarray
    kinds: np.ndarray
    distances: np.ndarray
    seeds: np.ndarray

    def select(self, mask: np.ndarray) -> SampleSet:
        return SampleSet(*(getattr(self, name)[mask] for name in FIELDS))


def load_config(path: Path | str = DEFAULT_CONFIG_PATH) -> dict:
    """config/colour.yaml: the chosen classifier and how samples are generated."""
    with open(path, encoding="utf-8") as handle:
        return yaml.safe_load(handle)


def ring_mask(points: np.ndarray, centre, axis, major: float, tube: float, tolerance: float) -> np.ndarray:
    """Points (N x 3) on the surface of a torus with hole axis `axis` (unit)."""
    q = points - np.asarray(centre)
    along = q @ axis
    radial = np.linalg.norm(q - np.outer(along, axis), axis=1)
    return np.abs(np.hypot(radial - major, along) - tube) <= tolerance


def cylinder_mask(points: np.ndarray, cylinder, tolerance: float) -> np.ndarray:
    """Points on the side or top of a vertical well standing on the floor."""
    radial = np.hypot(points[:, 0] - cylinder.x, points[:, 1] - cylinder.y)
    z = points[:, 2]
    side = (np.abs(radial - cylinder.radius) <= tolerance) & (z > tolerance) & (z <= cylinder.height)
    top = (radial <= cylinder.radius) & (np.abs(z - cylinder.height) <= tolerance)
    return side | top


def save_samples(train: SampleSet, heldout: SampleSet, path: Path = SAMPLES_PATH) -> None:
    arrays = {
        f"{prefix}_{name}": getattr(samples, name)
        for prefix, samples in (("train", train), ("heldout", heldout))
        for name in FIELDS
    }
    np.savez_compressed(path, **arrays)


def load_samples(path: Path = SAMPLES_PATH) -> tuple[SampleSet, SampleSet]:
    """(training, held-out) samples written by `make models-colours`."""
    if not Path(path).is_file():
        raise FileNotFoundError(f"colour samples {path} not found; run `make models-colours`")
    with np.load(path, allow_pickle=False) as data:
        return tuple(
            SampleSet(*(data[f"{prefix}_{name}"] for name in FIELDS)) for prefix in ("train", "heldout")
        )


def train_classifier(samples: SampleSet, config: dict) -> ColourClassifier:
    """The classifier config/colour.yaml chooses, fitted on `samples`."""
    chosen = config["classifier"]
    return ColourClassifier(
        chosen["method"],
        chosen["space"],
        int(chosen["k"]),
        samples.rgb,
        samples.labels,
        float(chosen.get("min_feature_sd", MIN_FEATURE_SD)),
    )
