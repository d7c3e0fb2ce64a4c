"""The colour classifier both detectors share: a mean colour in, one of six labels out.

The model file (`models/colours.npz`) holds the training samples (mean RGB
colours rendered by the simulator) with the method and colour space to use;
the classifier is fitted when loaded, which takes milliseconds for kNN and
keeps the file independent of scikit-learn's pickle format.
"""

from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from sklearn.base import ClassifierMixin
from sklearn.ensemble import RandomForestClassifier
from sklearn.naive_bayes import GaussianNB
from sklearn.neighbors import KNeighborsClassifier
from sklearn.svm import LinearSVC
from sklearn.tree import DecisionTreeClassifier

from erazem_colour.features import LABELS, SPACES, as_rgb_array, to_space

PACKAGE_DIR = Path(__file__).resolve().parents[2]
DEFAULT_MODEL_PATH = PACKAGE_DIR / "models" / "colours.npz"
DEFAULT_CONFIG_PATH = PACKAGE_DIR / "config" / "colour.yaml"

METHODS = ("knn", "decision_tree", "random_forest", "naive_bayes", "linear_svm")
MIN_FEATURE_SD = 0.03
"""Naive Bayes: the least standard deviation of a class's feature (features span about 0..1).
The rendered training greys (white, black) have exactly zero saturation, so without a floor
a grey mean tinted by 3 RGB units (shading, a background pixel) is astronomically unlikely
white and lands on whichever coloured class is least unlikely (yellow: gen_1049's white ring
was trusted as yellow)."""


def make_estimator(method: str, k: int = 5, seed: int = 0, var_smoothing: float = 1e-9) -> ClassifierMixin:
    """A fresh scikit-learn estimator for `method` (k is used by kNN only, var_smoothing by
    naive Bayes only: scikit-learn's share of the largest feature variance added to all)."""
    if method == "knn":
        return KNeighborsClassifier(n_neighbors=k)
    if method == "decision_tree":
        return DecisionTreeClassifier(random_state=seed)
    if method == "random_forest":
        return RandomForestClassifier(n_estimators=50, random_state=seed)
    if method == "naive_bayes":
        return GaussianNB(var_smoothing=var_smoothing)
    if method == "linear_svm":
        return LinearSVC(C=1.0, max_iter=20000, random_state=seed)
    raise ValueError(f"unknown colour classifier method {method!r}; expected one of {METHODS}")


@dataclass
class ColourClassifier:
    """A fitted classifier from mean RGB colours (0..255) to colour labels."""

    method: str
    space: str
    k: int
    samples_rgb: np.ndarray
    labels: np.ndarray
    min_feature_sd: float = MIN_FEATURE_SD

    def __post_init__(self) -> None:
        if self.space not in SPACES:
            raise ValueError(f"unknown colour space {self.space!r}; expected one of {SPACES}")
        self.samples_rgb = as_rgb_array(self.samples_rgb)
        self.labels = np.asarray(self.labels).astype(str)
        if len(self.labels) != len(self.samples_rgb) or len(self.labels) == 0:
            raise ValueError(
                f"colour model needs one label per sample, got {len(self.samples_rgb)} samples "
                f"and {len(self.labels)} labels"
            )
        unknown = sorted(set(self.labels) - set(LABELS))
        if unknown:
            raise ValueError(f"colour model has labels outside {LABELS}: {unknown}")
        features = to_space(self.samples_rgb, self.space)
        largest_variance = max(float(np.var(features, axis=0).max()), 1e-12)
        self._estimator = make_estimator(
            self.method, self.k, var_smoothing=self.min_feature_sd**2 / largest_variance
        )
        self._estimator.fit(features, self.labels)

    def predict(self, colours) -> list[str]:
        """Labels of N mean RGB colours (N x 3, 0..255)."""
        return [str(label) for label in self._estimator.predict(to_space(colours, self.space))]

    def predict_one(self, colour) -> str:
        """Label of one mean RGB colour."""
        return self.predict(colour)[0]

    def save(self, path: Path | str) -> None:
        np.savez_compressed(
            path,
            method=self.method,
            space=self.space,
            k=self.k,
            samples_rgb=self.samples_rgb.astype(np.float32),
            labels=self.labels,
            min_feature_sd=self.min_feature_sd,
        )

    @classmethod
    def load(cls, path: Path | str = DEFAULT_MODEL_PATH) -> ColourClassifier:
        """Read a model file written by `save` (by `make models-colours`)."""
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"colour model {path} not found; run `make models-colours`")
        try:
            with np.load(path, allow_pickle=False) as data:
                return cls(
                    str(data["method"]),
                    str(data["space"]),
                    int(data["k"]),
                    data["samples_rgb"],
                    data["labels"],
                    float(data["min_feature_sd"]) if "min_feature_sd" in data.files else MIN_FEATURE_SD,
                )
        except (zipfile.BadZipFile, KeyError, EOFError, OSError) as exc:
            raise ValueError(
                f"colour model {path} is unreadable ({exc}); rebuild it with `make models-colours`"
            ) from exc
