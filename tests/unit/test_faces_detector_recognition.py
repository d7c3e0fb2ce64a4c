"""Face recognition on small data: the committed CNN embeds camera views of
procedural people, the nearest gallery view names them (and the SVM, kept for
comparison), strangers come out `unknown`, the recogniser cache works, and bad
model files fail clearly."""

from dataclasses import dataclass

import numpy as np
import pytest
import torch

from erazem_world.faces import generate_face
from face_detector.augment import camera_view
from face_detector.embedding import DEFAULT_MODEL_PATH, INPUT_PX, FaceEmbedder, ModelFileError, load_network
from face_detector.recognition import (
    UNKNOWN_LABEL,
    NearestViewRecogniser,
    NearestViewSettings,
    RecogniserSettings,
    load_or_train,
    train_nearest_view,
    train_recogniser,
)
from face_detector.train import batch_hard_triplet_loss

SMALL = RecogniserSettings(views_per_face=24, calibration_views=12, strangers=8)


@dataclass(frozen=True)
class Entry:
    """The fields of erazem_world.gallery.GalleryEntry that recognition uses."""

    id: str
    image: np.ndarray


@pytest.fixture(scope="module")
def embedder():
    return FaceEmbedder(DEFAULT_MODEL_PATH, threads=1)


@pytest.fixture(scope="module")
def gallery():
    # seeds like a world's (disjoint from the CNN's training identities)
    specs = [("anna", 21, "dark", "long"), ("bea", 22, "dark", "long"), ("cilka", 23, "bright", "short")]
    return [Entry(name, generate_face(seed, hair, style, size_px=128)) for name, seed, hair, style in specs]


def test_triplet_loss_is_zero_when_identities_are_apart_and_positive_when_mixed():
    labels = torch.tensor([0, 0, 1, 1])
    apart = torch.tensor([[1.0, 0.0], [0.99, 0.141], [-1.0, 0.0], [-0.99, 0.141]])
    loss, satisfied = batch_hard_triplet_loss(torch.nn.functional.normalize(apart, dim=1), labels, 0.2)
    assert float(loss) == 0.0 and satisfied == 1.0
    mixed = torch.tensor([[1.0, 0.0], [-1.0, 0.0], [1.0, 0.01], [-1.0, 0.01]])
    loss, _ = batch_hard_triplet_loss(torch.nn.functional.normalize(mixed, dim=1), labels, 0.2)
    assert float(loss) > 1.0


def test_embeddings_are_unit_vectors_and_group_by_person(embedder, gallery):
    rng = np.random.default_rng(1)
    crops = [camera_view(entry.image, rng, INPUT_PX) for entry in gallery for _ in range(8)]
    emb = embedder.embed(crops)
    assert embedder.dim == 256, "the committed model is an ensemble of two 128-d networks"
    assert emb.shape == (24, embedder.dim)
    np.testing.assert_allclose(np.linalg.norm(emb, axis=1), 1.0, atol=1e-5)
    person = np.repeat(np.arange(3), 8)
    d = np.linalg.norm(emb[:, None] - emb[None], axis=2)
    same = d[(person[:, None] == person[None]) & ~np.eye(24, dtype=bool)].mean()
    other = d[person[:, None] != person[None]].mean()
    assert same < 0.6 * other, f"same-person distance {same:.2f} vs other {other:.2f}"


def test_svm_recognises_held_out_views_and_rejects_strangers(embedder, gallery):
    recogniser = train_recogniser(gallery, embedder, SMALL)
    rng = np.random.default_rng(99)
    crops = [camera_view(entry.image, rng, INPUT_PX) for entry in gallery for _ in range(15)]
    truth = np.repeat([entry.id for entry in gallery], 15)
    labels = [label for label, _ in recogniser.classify(embedder.embed(crops))]
    accuracy = np.mean(np.array(labels) == truth)
    assert accuracy >= 0.93, f"held-out accuracy {accuracy:.3f}: {recogniser.stats}"
    strangers = [generate_face(300 + i, size_px=128) for i in range(6)]
    stranger_crops = [camera_view(picture, rng, INPUT_PX) for picture in strangers for _ in range(5)]
    stranger_labels = [label for label, _ in recogniser.classify(embedder.embed(stranger_crops))]
    assert stranger_labels.count(UNKNOWN_LABEL) >= 0.5 * len(stranger_labels), stranger_labels


def test_nearest_view_names_held_out_views_and_rejects_strangers(embedder, gallery, tmp_path):
    recogniser, _ = load_or_train(gallery, embedder, tmp_path, NearestViewSettings(views_per_face=20))
    assert isinstance(recogniser, NearestViewRecogniser) and not recogniser.hybrid
    assert recogniser.threshold == NearestViewSettings().cnn_tolerance
    rng = np.random.default_rng(98)
    crops = [camera_view(entry.image, rng, INPUT_PX) for entry in gallery for _ in range(15)]
    truth = np.repeat([entry.id for entry in gallery], 15)
    labels = np.array([label for label, _ in recogniser.classify(embedder.embed(crops))])
    assert np.mean(labels == truth) >= 0.95, f"held-out accuracy {np.mean(labels == truth):.3f}"
    assert not np.any((labels != truth) & (labels != UNKNOWN_LABEL)), "a held-out view got another name"
    strangers = [generate_face(400 + i, size_px=128) for i in range(6)]
    stranger_crops = [camera_view(picture, rng, INPUT_PX) for picture in strangers for _ in range(5)]
    stranger_labels = [label for label, _ in recogniser.classify(embedder.embed(stranger_crops))]
    assert stranger_labels.count(UNKNOWN_LABEL) >= 0.8 * len(stranger_labels), stranger_labels


def test_the_crop_nearest_the_gallery_speaks_for_its_face():
    views = np.array([[1.0, 0.0], [0.0, 1.0]])
    recogniser = NearestViewRecogniser(
        views, np.array(["anna", "bea"]), ["anna", "bea"], 0.45, np.inf, "", {}, 2
    )
    # two faces of three crops: the first has one crop near anna among two far ones, the second none near
    crops = np.array([[0.7, 0.7], [0.95, 0.1], [-1.0, 0.0], [0.7, 0.7], [-0.7, 0.7], [0.0, -1.0]])
    (first, d_first), (second, _) = recogniser.classify(crops, crops_per_face=3)
    assert first == "anna" and d_first == pytest.approx(np.hypot(0.05, 0.1))
    assert second == UNKNOWN_LABEL, "no crop of the second face is within the tolerance of a view"
    assert [label for label, _ in recogniser.classify(crops)] == [UNKNOWN_LABEL, "anna"] + [UNKNOWN_LABEL] * 4
    with pytest.raises(ValueError, match="not groups of 4"):
        recogniser.classify(crops, crops_per_face=4)


def test_the_cnn_embeds_three_crops_a_face_and_dlib_one(embedder, gallery):
    class TwoPart:  # an embedder shaped like HybridEmbedder: the CNN's part, then another's
        def __init__(self, cnn):
            self.cnn, self.cnn_dim, self.dim = cnn, cnn.dim, cnn.dim + 2
            self.input_px, self.digest = cnn.input_px, "two-part"

        def embed(self, crops):
            return np.hstack([self.cnn.embed(crops), np.zeros((len(crops), 2), np.float32)])

    small = NearestViewSettings(views_per_face=4)
    assert train_nearest_view(gallery, embedder, small).crop_scales == small.crop_scales == (0.9, 1.0, 1.1)
    assert train_nearest_view(gallery, TwoPart(embedder), small).crop_scales == (1.0,)


def test_svm_cache_is_reused_and_keyed_by_the_gallery(embedder, gallery, tmp_path):
    first, cached = load_or_train(gallery, embedder, tmp_path, SMALL)
    assert not cached and len(list(tmp_path.glob("face_svm_*.pkl"))) == 1
    again, cached = load_or_train(gallery, embedder, tmp_path, SMALL)
    assert cached and again.key == first.key and again.labels == first.labels
    _, cached = load_or_train(gallery[:2], embedder, tmp_path, SMALL)
    assert not cached, "a different gallery must not reuse the cached SVM"
    (tmp_path / f"face_svm_{first.key}.pkl").write_bytes(b"not a pickle")
    with pytest.warns(RuntimeWarning, match="is unreadable"):
        _, cached = load_or_train(gallery, embedder, tmp_path, SMALL)
    assert not cached, "a broken cache entry is retrained"


def test_a_model_file_of_one_network_loads_as_a_one_member_ensemble(tmp_path):
    from face_detector.embedding import load_members

    (net, width), *_ = load_members(DEFAULT_MODEL_PATH)
    single = tmp_path / "single.pt"
    state = {k: v.detach().clone() for k, v in net.state_dict().items()}
    torch.save({"width": torch.tensor(width), "state_dict": state}, single)
    one = FaceEmbedder(single)
    crops = list(np.random.default_rng(2).integers(0, 256, (3, 48, 48, 3), dtype=np.uint8))
    assert one.dim == 128
    np.testing.assert_allclose(
        one.embed(crops), FaceEmbedder(DEFAULT_MODEL_PATH).embed(crops)[:, :128] * np.sqrt(2), atol=1e-5
    )


def test_missing_or_corrupt_model_gives_a_clear_error(tmp_path):
    missing = tmp_path / "nothing.pt"
    with pytest.raises(ModelFileError, match="nothing.pt is missing"):
        load_network(missing)
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(b"\x00garbage")
    with pytest.raises(ModelFileError, match="corrupt.pt is corrupt"):
        FaceEmbedder(corrupt)
