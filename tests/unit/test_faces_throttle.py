"""Throttled embedding: tracks keep the sharpest crop, release the rest, hand one crop per track
per period to the embedder; the worker process embeds like the in-process CNN; the node's queue
labels each face with its own verdict or its track's."""

import numpy as np

from face_detector.detection import FaceBox
from face_detector.embedding import FaceEmbedder
from face_detector.pipeline import FaceObservation
from face_detector.throttle import EmbeddingQueue, FaceTracks, RemoteEmbedder, sharpness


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


def _face(x: float, edge: int, seed: int) -> FaceObservation:
    """A face at (x, 2) in map whose Haar box is `edge` pixels, with two classifier crops."""
    crops = [_crop(True, seed), _crop(True, seed + 100)]
    return FaceObservation(
        FaceBox(0, 0, edge, edge),
        1.0,
        np.array([x, 2.0, 0.35]),
        0.0,
        (x, 1.4, 1.57),
        crops[0],
        classifier_crops=crops,
    )


def test_the_queue_embeds_each_tracks_largest_view_and_labels_the_others_with_the_tracks_verdict():
    embedded = []

    def embed(crops):
        embedded.append(len(crops))
        return np.zeros((len(crops), 4))

    def classify(embeddings, per_face):
        assert len(embeddings) == 2 * per_face == 2 * 2  # two faces, two crops each
        return [("anna", 0.4), ("unknown", 0.05)]

    queue = EmbeddingQueue(FaceTracks(radius_m=0.5, period_s=0.5, timeout_s=2.0), embed, classify, 2)
    small, large, other = _face(1.0, 30, 1), _face(1.1, 60, 2), _face(3.0, 40, 3)
    assert queue.offer("frame 1", small, 0.0) == []  # waits for the worker
    assert queue.offer("frame 2", large, 0.1) == [("frame 1", small)]  # a nearer view replaces it
    assert small.label == "unknown"  # the track has no verdict yet
    assert queue.offer("frame 2", other, 0.1) == []  # another track
    due, released = queue.take_due(0.2)
    assert len(due) == 2 and released == []
    labelled, error = queue.label(due)
    assert error == "" and embedded == [4]
    verdicts = {
        frame_face[1].position[0]: (frame_face[1].label, frame_face[1].margin) for frame_face in labelled
    }
    assert verdicts == {1.1: ("anna", 0.4), 3.0: ("unknown", 0.05)}
    # until its next turn a track's faces go out at once, with the track's majority verdict
    later = _face(1.0, 20, 4)
    assert queue.offer("frame 3", later, 0.3) == [] and queue.take_due(0.4)[0] == []
    smaller = _face(1.0, 10, 5)
    assert queue.offer("frame 4", smaller, 0.45) == [("frame 4", smaller)] and smaller.label == "anna"
    _, released = queue.take_due(3.0)  # both tracks unseen for over 2 s: what they held goes out
    assert released == [("frame 3", later)] and later.label == "anna"


def test_a_failed_embedding_in_the_queue_leaves_its_faces_unknown_and_the_tracks_unvoted():
    def broken(_crops):
        raise RuntimeError("worker died")

    queue = EmbeddingQueue(FaceTracks(), broken, None, 2)
    face = _face(1.0, 30, 1)
    queue.offer("frame", face, 0.0)
    labelled, error = queue.label(queue.take_due(0.0)[0])
    assert labelled == [("frame", face)] and face.label == "unknown" and np.isnan(face.margin)
    assert error == "worker died" and queue.tracks.tracks[0].label == "unknown"
