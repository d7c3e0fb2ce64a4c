"""Throttled embedding: tracks keep the sharpest crop, release the rest, hand one crop per track
per period to the embedder; the worker process embeds like the in-process CNN."""

import numpy as np

from face_detector.embedding import FaceEmbedder
from face_detector.throttle import FaceTracks, RemoteEmbedder, sharpness


def _crop(sharp: bool, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    crop = np.full((48, 48, 3), 128, np.uint8)
    if sharp:
        crop[::4] = rng.integers(0, 255, crop[::4].shape, dtype=np.uint8)
    return crop


def test_sharpness_prefers_detail():
    assert sharpness(_crop(True)) > 100.0 * max(sharpness(_crop(False)), 1e-3)


def test_tracks_hold_the_sharpest_crop_and_release_the_others():
    tracks = FaceTracks(radius_m=0.5, period_s=0.5, timeout_s=2.0)
    assert tracks.offer((1.0, 2.0), _crop(False), "blurred", 0.0) == []
    # replaced by a sharper one: published now, with the track's label (none voted yet)
    assert tracks.offer((1.1, 2.0), _crop(True), "sharp", 0.1) == [("blurred", "unknown")]
    assert tracks.offer((1.05, 2.1), _crop(False), "blurred 2", 0.2) == [("blurred 2", "unknown")]
    assert tracks.offer((3.0, 2.0), _crop(False), "other face", 0.2) == []  # a second track
    due, released = tracks.take_due(0.3)
    assert sorted(item for _, item, _ in due) == ["other face", "sharp"] and released == []
    first = next(track for _, item, track in due if item == "sharp")
    assert tracks.vote(first, "anna") == "anna"
    assert tracks.vote(first, "unknown") == "anna"  # an unknown verdict does not outvote a name
    assert tracks.offer((1.0, 2.0), _crop(True, 1), "too soon", 0.4) == []
    assert tracks.offer((1.0, 2.0), _crop(False), "blurred 3", 0.45) == [("blurred 3", "anna")]
    due, _ = tracks.take_due(0.5)
    assert due == []  # this track was embedded 0.2 s ago, period 0.5 s
    due, _ = tracks.take_due(0.85)
    assert [item for _, item, _ in due] == ["too soon"]
    tracks.vote(due[0][2], "bea")
    assert tracks.vote(due[0][2], "bea") == "bea"  # the majority of the verdicts
    tracks.offer((1.0, 2.0), _crop(True, 2), "left behind", 1.0)
    _, released = tracks.take_due(3.5)  # not seen for 2.5 s: forgotten, its crop published as it is
    assert released == [("left behind", "bea")] and tracks.tracks == []


def test_worker_process_embeds_like_the_in_process_cnn():
    crops = [_crop(True, seed) for seed in range(3)]
    local = FaceEmbedder(threads=1)
    remote = RemoteEmbedder("cnn", "", local.input_px, local.digest)
    try:
        np.testing.assert_allclose(remote.embed(crops), local.embed(crops), atol=1e-5)
        assert remote.embed([]).shape == (0, local.dim)
    finally:
        remote.close()
    assert remote.process.returncode == 0


def test_a_given_score_decides_over_sharpness():
    tracks = FaceTracks()
    tracks.offer((0.0, 0.0), _crop(False), "large box", 0.0, score=71.0)
    assert tracks.offer((0.0, 0.0), _crop(True), "tight box", 0.1, score=62.0) == [("tight box", "unknown")]
