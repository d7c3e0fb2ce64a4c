"""recogniser: auto runs dlib only for worlds with photographed faces."""

import pytest

from erazem_world.loader import load_world
from face_detector.embed_server import choose_recogniser


@pytest.mark.parametrize("world, expected", [("default", "cnn"), ("photos", "hybrid")])
def test_auto_picks_hybrid_only_for_photographs(world, expected):
    assert choose_recogniser("auto", load_world(world).people) == expected


def test_an_explicit_kind_is_kept():
    people = load_world("default").people
    assert choose_recogniser("hybrid", people) == "hybrid"
    assert choose_recogniser("cnn", load_world("photos").people) == "cnn"
