"""Colour features and the shared classifier: spaces, fitting, the model file, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from erazem_colour.classifier import METHODS, ColourClassifier
from erazem_colour.features import LABELS, SPACES, to_space

PRIMARIES = {
    "black": (20, 20, 20),
    "white": (235, 235, 235),
    "red": (200, 25, 25),
    "green": (25, 180, 40),
    "blue": (25, 40, 200),
    "yellow": (220, 210, 30),
}


def shaded_samples(n_per_label: int = 40, seed: int = 0):
    """Each primary under brightness 0.5..1.1 with a little colour noise."""
    rng = np.random.default_rng(seed)
    colours, labels = [], []
    for label, base in PRIMARIES.items():
        gain = rng.uniform(0.5, 1.1, (n_per_label, 1))
        colours.append(np.clip(np.asarray(base) * gain + rng.normal(0, 6, (n_per_label, 3)), 0, 255))
        labels += [label] * n_per_label
    return np.concatenate(colours), np.array(labels)


@pytest.mark.parametrize("space", SPACES)
def test_features_are_scaled_and_hue_is_circular(space):
    features = to_space([[255, 0, 0], [0, 0, 0], [255, 255, 255]], space)
    assert features.shape[0] == 3 and np.all(np.abs(features) <= 1.0 + 1e-6)
    if space == "hsv":
        near_red_a, near_red_b = to_space([[255, 0, 8], [255, 8, 0]], "hsv")
        assert np.linalg.norm(near_red_a - near_red_b) < 0.1


@pytest.mark.parametrize("method", METHODS)
def test_every_method_separates_the_six_colours(method):
    colours, labels = shaded_samples()
    test_colours, test_labels = shaded_samples(seed=1)
    classifier = ColourClassifier(method, "rgb", 5, colours, labels)
    accuracy = np.mean(np.array(classifier.predict(test_colours)) == test_labels)
    assert accuracy > 0.9, f"{method}: accuracy {accuracy:.2f}"


def test_the_shipped_model_calls_a_slightly_tinted_grey_white_not_yellow():
    """gen_1049: the white ring's masked mean read (176, 179, 176) and was trusted as yellow. The
    rendered training greys have exactly zero saturation; without a variance floor naive Bayes
    finds any tint impossibly unlikely for white."""
    shipped = ColourClassifier.load()
    tinted = [(176, 179, 176), (184, 192, 185), (180, 176, 176), (176, 176, 180), (150, 152, 150)]
    assert shipped.predict(tinted) == ["white"] * len(tinted)
    assert shipped.predict([(40, 44, 40), (20, 18, 18)]) == ["black", "black"]
    assert shipped.predict([(200, 190, 60), (60, 60, 200), (200, 40, 40), (30, 160, 40)]) == [
        "yellow",
        "blue",
        "red",
        "green",
    ]
    floorless = ColourClassifier(
        shipped.method, shipped.space, shipped.k, shipped.samples_rgb, shipped.labels, min_feature_sd=1e-6
    )
    assert floorless.predict_one((176, 179, 176)) != "white", "the training greys gained a spread"


def test_model_file_round_trip(tmp_path):
    colours, labels = shaded_samples()
    classifier = ColourClassifier("knn", "lab", 3, colours, labels)
    path = tmp_path / "colours.npz"
    classifier.save(path)
    loaded = ColourClassifier.load(path)
    assert (loaded.method, loaded.space, loaded.k) == ("knn", "lab", 3)
    assert loaded.min_feature_sd == classifier.min_feature_sd
    assert loaded.predict_one((190, 30, 30)) == "red"
    assert loaded.predict(list(PRIMARIES.values())) == list(PRIMARIES)


def test_bad_input_names_the_problem(tmp_path):
    colours, labels = shaded_samples(5)
    with pytest.raises(ValueError, match="colour space"):
        ColourClassifier("knn", "xyz", 3, colours, labels)
    with pytest.raises(ValueError, match="method"):
        ColourClassifier("magic", "rgb", 3, colours, labels)
    with pytest.raises(ValueError, match="labels outside"):
        ColourClassifier("knn", "rgb", 3, colours, np.array(["purple"] * len(colours)))
    classifier = ColourClassifier("knn", "rgb", 3, colours, labels)
    with pytest.raises(ValueError, match="NaN"):
        classifier.predict_one((np.nan, 0, 0))
    with pytest.raises(ValueError, match="N x 3"):
        classifier.predict([[1, 2]])
    with pytest.raises(FileNotFoundError, match="models-colours"):
        ColourClassifier.load(tmp_path / "missing.npz")


def test_labels_are_the_contract_labels():
    assert LABELS == ("black", "white", "red", "green", "blue", "yellow")
