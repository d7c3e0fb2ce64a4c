"""Colour samples and the committed model: object masks, saved samples, the simulator's colours."""

from __future__ import annotations

import math

import numpy as np
import yaml

from erazem_colour.classifier import ColourClassifier
from erazem_colour.samples import cylinder_mask, load_samples, ring_mask
from erazem_world.world import Cylinder
from support import REPO_ROOT

BRIDGE_CONFIG_PATH = REPO_ROOT / "catkin_ws" / "src" / "pybullet_bridge" / "config" / "bridge.yaml"


def test_ring_mask_keeps_the_torus_surface_only():
    axis = np.array([0.0, 1.0, 0.0])
    phi = np.linspace(0, 2 * math.pi, 50)
    on_tube = np.stack([0.085 * np.cos(phi), np.zeros_like(phi), 0.8 + 0.085 * np.sin(phi)], axis=1)
    hole = np.array([[0.0, 0.0, 0.8], [0.0, 0.0, 0.8 + 0.03]])
    assert ring_mask(on_tube, (0.0, 0.0, 0.8), axis, 0.07, 0.015, 0.005).all()
    assert not ring_mask(hole, (0.0, 0.0, 0.8), axis, 0.07, 0.015, 0.005).any()


def test_cylinder_mask_takes_side_and_top_not_floor():
    well = Cylinder("red", 1.0, 2.0, 0.12, 0.45)
    points = np.array([[1.12, 2.0, 0.2], [1.0, 2.05, 0.45], [1.12, 2.0, 0.0], [1.3, 2.0, 0.2]])
    np.testing.assert_array_equal(cylinder_mask(points, well, 0.006), [True, True, False, False])


def test_committed_model_and_samples_label_the_simulators_colours():
    classifier = ColourClassifier.load()
    train, heldout = load_samples()
    assert len(train.rgb) > 100 and len(heldout.rgb) > 50
    assert set(train.labels) == {"black", "white", "red", "green", "blue", "yellow"}
    assert set(train.seeds).isdisjoint(heldout.seeds), "held-out worlds must not be trained on"
    colours = yaml.safe_load(BRIDGE_CONFIG_PATH.read_text())["sim"]["appearance"]["colours"]
    for label, rgba in colours.items():
        for brightness in (0.6, 0.9):
            assert classifier.predict_one(np.asarray(rgba[:3]) * 255 * brightness) == label, (
                label,
                brightness,
            )
