"""Recognition on photographs of real people (worlds/faces_real/): the hybrid CNN + dlib
recogniser names camera views of the photo world's people and calls a person who is not
in the gallery `unknown`; the CNN alone does not hold on photos."""

import numpy as np
import pytest

from erazem_world.gallery import face_gallery
from erazem_world.loader import load_world
from face_detector.augment import camera_view
from face_detector.dlib_embedding import HybridEmbedder
from face_detector.embedding import FaceEmbedder
from face_detector.recognition import UNKNOWN_LABEL, NearestViewSettings, train_nearest_view

SMALL = NearestViewSettings(views_per_face=8)


@pytest.fixture(scope="module")
def gallery():
    return face_gallery(load_world("photos"), size_px=128)


@pytest.fixture(scope="module")
def embedder():
    return HybridEmbedder(FaceEmbedder(threads=1))


@pytest.fixture(scope="module")
def held_out(gallery, embedder):
    rng = np.random.default_rng(11)  # not the training seed
    crops = [camera_view(g.image, rng, embedder.input_px) for g in gallery for _ in range(3)]
    return embedder.embed(crops), np.repeat([g.id for g in gallery], 3)


def test_photo_world_has_six_photographed_people(gallery):
    assert len(gallery) == 6 and {g.role for g in gallery} == {"gargamel", "woman"}


def test_hybrid_names_held_out_views_of_photographs(gallery, embedder, held_out):
    recogniser = train_nearest_view(gallery, embedder, SMALL)
    x, y = held_out
    labels = np.array([label for label, _ in recogniser.classify(x)])
    assert np.mean(labels == y) >= 17 / 18, list(zip(labels, y))


def test_a_photographed_stranger_is_unknown(gallery, embedder, held_out):
    x, y = held_out
    rejected = []
    for left_out in ("gargamel", "woman_3"):
        recogniser = train_nearest_view([g for g in gallery if g.id != left_out], embedder, SMALL)
        rejected += [label == UNKNOWN_LABEL for label, _ in recogniser.classify(x[y == left_out])]
    assert np.mean(rejected) >= 5 / 6
