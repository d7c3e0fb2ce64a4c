"""Per-world face recognition from the world's gallery: nearest gallery view, or an SVM.

The gallery (erazem_world.gallery: id, role, picture, hair attributes) is all
the robot knows about people beforehand. Each picture is seen through
`augment.camera_view` many times and embedded. The robot's recogniser
(NearestViewRecogniser) names a face after the gallery view nearest to its
embedding and calls it `unknown` when that view is farther than a tolerance:
with a metric embedding (the triplet-trained CNN, dlib's descriptor) a
stranger lies far from every view, and a person left out of the gallery comes
out `unknown` far more often than with the SVM (bench/bench_faces.py, README).
The student team's classifier, a linear SVM (C = 0.05) on the embeddings with
a margin threshold calibrated on held-out views and strangers
(FaceRecogniser), is kept for comparison. Either is cached under a key made of
the gallery's ids and pictures, the embedder's weights and the settings (by
default in $ERAZEM_ROOT/.ros/face_svm_<key>.pkl), so launching a world whose
gallery the cache does not cover builds it (seconds, no simulator).

Hair colour and style are not classified from the image: they come from the
gallery by the recognised id (GalleryEntry.hair_colour / hairstyle).
"""

from __future__ import annotations

import hashlib
import os
import pickle
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
from sklearn.svm import LinearSVC

from erazem_world.faces import generate_face
from face_detector.augment import ViewRanges, camera_view
from face_detector.embedding import EMBEDDING_DIM, FaceEmbedder

UNKNOWN_LABEL = "unknown"
STRANGER_SEED_BASE = 200_000  # seeds of the calibration strangers (CNN training uses 100_000+)
CACHE_VERSION = 2


@dataclass(frozen=True)
class RecogniserSettings:
    """How the per-world SVM is trained (part of the cache key)."""

    svm_c: float = 0.05
    views_per_face: int = 80
    calibration_views: int = 30
    strangers: int = 24
    picture_px: int = 128
    seed: int = 5
    gallery_quantile: float = 0.01  # keep 99 % of held-out gallery views above the threshold ...
    stranger_quantile: float = 0.95  # ... and put 95 % of strangers below it where both fit


@dataclass
class FaceRecogniser:
    """A trained SVM with its labels and the margin below which a face is `unknown`."""

    svm: LinearSVC
    labels: list[str]
    threshold: float
    key: str
    stats: dict = field(default_factory=dict)
    crop_scales: tuple = (1.0,)  # the crops embedded per face, as multiples of the Haar box edge

    def margins(self, embeddings: np.ndarray) -> np.ndarray:
        """N x classes one-vs-rest decision values."""
        scores = self.svm.decision_function(np.atleast_2d(embeddings))
        if scores.ndim == 1:  # two classes: sklearn gives one column for the second class
            scores = np.stack([-scores, scores], axis=1)
        return scores

    def classify(self, embeddings: np.ndarray, crops_per_face: int = 1) -> list[tuple[str, float]]:
        """(label or 'unknown', best margin) per face of `crops_per_face` rows (each class its best crop)."""
        scores = self.margins(embeddings)
        if crops_per_face > 1:
            scores = scores.reshape(-1, crops_per_face, scores.shape[1]).max(axis=1)
        best = scores.argmax(axis=1)
        out = []
        for row, index in enumerate(best):
            margin = float(scores[row, index])
            label = self.svm.classes_[index]
            out.append((str(label) if margin >= self.threshold else UNKNOWN_LABEL, margin))
        return out


def gallery_key(gallery, embedder: FaceEmbedder, settings: RecogniserSettings) -> str:
    """Hash of what the SVM depends on: ids and pictures, CNN weights, settings."""
    digest = hashlib.sha256()
    digest.update(f"v{CACHE_VERSION}|{embedder.digest}|{settings}".encode())
    for entry in gallery:
        digest.update(entry.id.encode())
        digest.update(np.ascontiguousarray(entry.image).tobytes())
    return digest.hexdigest()[:20]


def views(
    pictures: list[np.ndarray], count: int, rng: np.random.Generator, ranges: ViewRanges, out_px: int = 48
) -> list:
    """`count` camera views of each picture, in picture order, `out_px` square (the embedder's input)."""
    return [camera_view(p, rng, out_px, ranges) for p in pictures for _ in range(count)]


def stranger_pictures(count: int, size_px: int) -> list[np.ndarray]:
    """Pictures of procedural people who are in no world (threshold calibration)."""
    return [generate_face(STRANGER_SEED_BASE + i, size_px=size_px) for i in range(count)]


def train_recogniser(
    gallery,
    embedder,
    settings: RecogniserSettings = RecogniserSettings(),
    ranges: ViewRanges | None = None,
) -> FaceRecogniser:
    """Train the SVM on augmented gallery views and calibrate the unknown threshold."""
    ranges = ranges or ViewRanges()
    if not gallery:
        raise ValueError("the face gallery is empty: the world has no people to recognise")
    rng = np.random.default_rng(settings.seed)
    px = embedder.input_px
    pictures = [_resized(entry.image, settings.picture_px) for entry in gallery]
    ids = [entry.id for entry in gallery]
    x_train = embedder.embed(views(pictures, settings.views_per_face, rng, ranges, px))
    y_train = np.repeat(ids, settings.views_per_face)
    strangers = stranger_pictures(settings.strangers, settings.picture_px)
    x_extra = None
    if len(set(ids)) < 2:  # one person: the strangers are the other class
        x_extra = embedder.embed(views(strangers, 4, rng, ranges, px))
    x_held = embedder.embed(views(pictures, settings.calibration_views, rng, ranges, px))
    y_held = np.repeat(ids, settings.calibration_views)
    x_strange = embedder.embed(views(strangers, max(1, settings.calibration_views // 6), rng, ranges, px))
    return fit_recogniser(
        x_train,
        y_train,
        x_held,
        y_held,
        x_strange,
        settings,
        gallery_key(gallery, embedder, settings),
        x_extra,
    )


def fit_recogniser(
    x_train: np.ndarray,
    y_train: np.ndarray,
    x_held: np.ndarray,
    y_held: np.ndarray,
    x_strange: np.ndarray,
    settings: RecogniserSettings = RecogniserSettings(),
    key: str = "",
    x_extra_strangers: np.ndarray | None = None,
) -> FaceRecogniser:
    """SVM and unknown threshold from embeddings (benchmarks reuse one set of embeddings for many fits).

    `x_extra_strangers` are trained as the class `unknown` (needed when the gallery has one person).
    """
    ids = list(dict.fromkeys(str(y) for y in y_train))
    if x_extra_strangers is not None and len(x_extra_strangers):
        x_train = np.concatenate([x_train, x_extra_strangers])
        y_train = np.concatenate([y_train, np.repeat(UNKNOWN_LABEL, len(x_extra_strangers))])
    svm = LinearSVC(C=settings.svm_c, max_iter=20_000).fit(x_train, y_train)
    recogniser = FaceRecogniser(svm, ids, threshold=-np.inf, key=key)
    held = recogniser.margins(x_held)
    best_held = held.max(axis=1)
    best_strange = recogniser.margins(x_strange).max(axis=1)
    keep = float(np.quantile(best_held, settings.gallery_quantile))
    reject = float(np.quantile(best_strange, settings.stranger_quantile))
    recogniser.threshold = 0.5 * (keep + reject) if reject < keep else keep
    predicted = svm.classes_[held.argmax(axis=1)]
    recogniser.stats = {
        "held_out_accuracy": float(np.mean((predicted == y_held) & (best_held >= recogniser.threshold))),
        "stranger_rejection": float(np.mean(best_strange < recogniser.threshold)),
        "threshold": recogniser.threshold,
        "train_views": int(len(y_train)),
    }
    return recogniser


def _resized(image: np.ndarray, size_px: int) -> np.ndarray:
    if image.shape[0] == size_px:
        return image
    return cv2.resize(image, (size_px, size_px), interpolation=cv2.INTER_AREA)


def default_cache_dir() -> Path:
    """$ERAZEM_ROOT/.ros (env.sh sets ERAZEM_ROOT; tests give ROS_HOME a temporary folder, this
    keeps one cache for all runs), else $ROS_HOME, else ~/.ros."""
    if os.environ.get("ERAZEM_ROOT"):
        return Path(os.environ["ERAZEM_ROOT"]) / ".ros"
    return Path(os.environ.get("ROS_HOME") or Path.home() / ".ros")


def load_or_train(
    gallery,
    embedder,
    cache_dir: Path | None = None,
    settings: RecogniserSettings | NearestViewSettings | None = None,
    retrain: bool = False,
):
    """The cached recogniser for this gallery, or a newly trained (and cached) one; (recogniser, was_cached).

    Both embedders get a NearestViewRecogniser unless RecogniserSettings ask for the SVM (the student
    team's classifier, kept for comparison: bench_faces.py). The cache file is
    <cache_dir>/face_svm_<key>.pkl; `retrain` ignores an existing one. A cache file that cannot be
    read (torn by a crash, foreign) is retrained and overwritten, with a RuntimeWarning naming it.
    """
    settings = settings or NearestViewSettings()
    cache_dir = Path(cache_dir or default_cache_dir())
    key = gallery_key(gallery, embedder, settings)
    path = cache_dir / f"face_svm_{key}.pkl"
    if path.is_file() and not retrain:
        try:
            with open(path, "rb") as handle:
                cached = pickle.load(handle)
            if isinstance(cached, (FaceRecogniser, NearestViewRecogniser)) and cached.key == key:
                return cached, True
        except Exception as exc:  # unpickling garbage raises almost any type
            warnings.warn(
                f"face recogniser cache {path} is unreadable ({type(exc).__name__}: {exc}); retraining",
                RuntimeWarning,
                stacklevel=2,
            )
    if isinstance(settings, NearestViewSettings):
        recogniser = train_nearest_view(gallery, embedder, settings)
    else:
        recogniser = train_recogniser(gallery, embedder, settings)
    cache_dir.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".{os.getpid()}.tmp")
    with open(tmp, "wb") as handle:
        pickle.dump(recogniser, handle)
    tmp.replace(path)
    return recogniser, False


@dataclass(frozen=True)
class NearestViewSettings:
    """How the nearest-view recogniser is built (part of the cache key); tolerances measured in
    bench/bench_faces.py on held-out renders of both kinds (README, faces)."""

    views_per_face: int = 30
    picture_px: int = 128
    seed: int = 5
    cnn_tolerance: float = (
        0.45  # a face farther than this from its person's nearest view (CNN part) is unknown
    )
    dlib_tolerance: float = (
        0.45  # ... (dlib part; dlib's own same-person rule is 0.6, too loose for 6 people)
    )
    crop_scales: tuple = (0.9, 1.0, 1.1)  # Haar box edges embedded per face (CNN); the nearest names it
    hybrid_crop_scales: tuple = (1.0,)  # with dlib (140-180 ms a crop) one crop, the Haar box itself


@dataclass
class NearestViewRecogniser:
    """Gallery views embedded by the node's embedder; a face is the person of its nearest view.

    With HybridEmbedder views ([CNN | dlib]) dlib's part names the nearest view and each part
    can veto: the face is `unknown` when it is farther than `dlib_tolerance` from that view (dlib) or
    farther than `cnn_tolerance` from that person's nearest view (CNN). With the CNN alone (128-d) the
    CNN names the view and `cnn_tolerance` alone decides `unknown`. `cnn_dim` says where the CNN's part
    ends (128 per network of the embedding ensemble).

    A face may be embedded from several crops (`crop_scales`: the Haar box shrunk and grown about
    its centre, because Haar's box edge varies from frame to frame): the crop nearest the gallery
    names it. On held-out renders this took the CNN from 0.984-0.992 to 0.992-1.0 per detection.
    """

    views: np.ndarray  # N x cnn_dim (CNN) or N x (cnn_dim + 128) (CNN | dlib)
    view_labels: np.ndarray  # N ids
    labels: list[str]
    cnn_tolerance: float
    dlib_tolerance: float
    key: str
    stats: dict = field(default_factory=dict)
    cnn_dim: int = EMBEDDING_DIM  # the CNN part's width: 128 per member of the embedding ensemble
    crop_scales: tuple = (1.0,)  # the crops embedded per face, as multiples of the Haar box edge

    @property
    def hybrid(self) -> bool:
        """True when the views carry dlib's part after the CNN's."""
        return self.views.shape[1] > self.cnn_dim

    @property
    def threshold(self) -> float:
        """The tolerance of the part that names the face (the node logs it as the unknown threshold)."""
        return self.dlib_tolerance if self.hybrid else self.cnn_tolerance

    def distances(self, embeddings: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(label of the nearest view, its distance in the naming part, the CNN distance to that
        person's nearest view)."""
        embeddings = np.atleast_2d(embeddings)
        cnn = self.cnn_dim
        d_cnn = np.linalg.norm(embeddings[:, None, :cnn] - self.views[None, :, :cnn], axis=2)
        d_name = (
            np.linalg.norm(embeddings[:, None, cnn:] - self.views[None, :, cnn:], axis=2)
            if self.hybrid
            else d_cnn
        )
        labels = self.view_labels[d_name.argmin(axis=1)]
        same = self.view_labels[None, :] == labels[:, None]
        return labels, d_name.min(axis=1), np.where(same, d_cnn, np.inf).min(axis=1)

    def classify(self, embeddings: np.ndarray, crops_per_face: int = 1) -> list[tuple[str, float]]:
        """(label or 'unknown', distance in the naming part) per face: rows come in groups of
        `crops_per_face` crops of one face, and the crop nearest a gallery view speaks for it."""
        labels, d_name, d_cnn = self.distances(embeddings)
        if crops_per_face > 1:
            if len(labels) % crops_per_face:
                raise ValueError(f"{len(labels)} embeddings are not groups of {crops_per_face} crops")
            rows = np.arange(0, len(labels), crops_per_face)
            rows = rows + d_name.reshape(-1, crops_per_face).argmin(axis=1)
            labels, d_name, d_cnn = labels[rows], d_name[rows], d_cnn[rows]
        name_tolerance = self.dlib_tolerance if self.hybrid else np.inf
        return [
            (str(label) if dn < name_tolerance and dc < self.cnn_tolerance else UNKNOWN_LABEL, float(dn))
            for label, dn, dc in zip(labels, d_name, d_cnn)
        ]


def train_nearest_view(
    gallery, embedder, settings: NearestViewSettings = NearestViewSettings(), ranges: ViewRanges | None = None
) -> NearestViewRecogniser:
    """Embed `views_per_face` camera views of each gallery picture (no training beyond that)."""
    if not gallery:
        raise ValueError("the face gallery is empty: the world has no people to recognise")
    rng = np.random.default_rng(settings.seed)
    pictures = [_resized(entry.image, settings.picture_px) for entry in gallery]
    ids = [entry.id for entry in gallery]
    x = embedder.embed(
        views(pictures, settings.views_per_face, rng, ranges or ViewRanges(), embedder.input_px)
    )
    key = gallery_key(gallery, embedder, settings)
    cnn_dim = getattr(embedder, "cnn_dim", embedder.dim)
    return NearestViewRecogniser(
        x,
        np.repeat(ids, settings.views_per_face),
        ids,
        settings.cnn_tolerance,
        settings.dlib_tolerance,
        key,
        {"train_views": int(len(x))},
        cnn_dim,
        settings.hybrid_crop_scales if embedder.dim > cnn_dim else settings.crop_scales,
    )
