"""dlib's ResNet face descriptor (the student team's embedding, via face_recognition's models).

The network was trained by dlib on millions of photographs of real people, so
it tells real faces apart where the project's small CNN (trained on procedural
faces only) does not. The model files come from the `face-recognition-models`
wheel (installed by requirements.txt) and load offline. The Haar crop is taken
as the face rectangle: the 5-point shape predictor finds eyes and nose in it,
dlib aligns a 150 x 150 chip and the ResNet maps it to a 128-d vector in which
one person's views lie within about 0.6 of each other. Slow (about 40 ms per
crop on a free core, 120-150 ms on the loaded 2-core machine): the node runs
it on a throttled subset of crops (face_detector.throttle).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from face_detector.embedding import ModelFileError

DLIB_INPUT_PX = 150  # the crop edge handed to dlib (its aligned chip is 150 x 150 too)
DLIB_DIM = 128  # dlib's face descriptor


def _model_paths() -> tuple[Path, Path]:
    try:
        import face_recognition_models as models
    except ImportError as exc:
        raise ModelFileError(
            "dlib face descriptor: the `face-recognition-models` package is missing; run `make setup`"
        ) from exc
    return Path(models.pose_predictor_five_point_model_location()), Path(
        models.face_recognition_model_location()
    )


class DlibEmbedder:
    """Loads the shape predictor and the ResNet once; embeds RGB uint8 face crops."""

    input_px = DLIB_INPUT_PX
    name = "dlib"
    dim = DLIB_DIM

    def __init__(self, num_jitters: int = 0, padding: float = 0.25):
        try:
            import dlib
        except ImportError as exc:
            raise ModelFileError("dlib face descriptor: `dlib-bin` is missing; run `make setup`") from exc
        shape_path, net_path = _model_paths()
        for path in (shape_path, net_path):
            if not path.is_file():
                raise ModelFileError(f"dlib face descriptor: model file {path} is missing; run `make setup`")
        self._dlib = dlib
        self.shape_predictor = dlib.shape_predictor(str(shape_path))
        self.net = dlib.face_recognition_model_v1(str(net_path))
        self.num_jitters = num_jitters
        self.padding = padding
        digest = hashlib.sha256(f"dlib|{num_jitters}|{padding}|".encode())
        for path in (shape_path, net_path):
            digest.update(f"{path.name}:{path.stat().st_size}".encode())
        self.digest = digest.hexdigest()[:16]

    def embed(self, crops: list[np.ndarray] | np.ndarray, batch_size: int = 0) -> np.ndarray:
        """N x 128 float32 descriptors; each crop is taken as one face box filling it."""
        out = np.zeros((len(crops), DLIB_DIM), np.float32)
        for index, crop in enumerate(crops):
            image = np.ascontiguousarray(crop, dtype=np.uint8)
            h, w = image.shape[:2]
            shape = self.shape_predictor(image, self._dlib.rectangle(0, 0, w - 1, h - 1))
            out[index] = np.asarray(
                self.net.compute_face_descriptor(image, shape, self.num_jitters, self.padding), np.float32
            )
        return out


class HybridEmbedder:
    """[CNN | dlib] per crop (the CNN's dim + 128): dlib names the person, each part can veto a stranger.

    On the held-out renders dlib's nearest view named every face of both kinds
    right, but procedural strangers lie as close to the gallery as its own
    people do in dlib's space (it has never seen drawn faces), while the
    project's CNN separates procedural strangers and not photographed ones:
    a face must be near its person in both spaces to be recognised.
    """

    input_px = DLIB_INPUT_PX
    name = "cnn+dlib"

    def __init__(self, cnn, dlib_embedder: DlibEmbedder | None = None):
        self.cnn = cnn
        self.dlib = dlib_embedder or DlibEmbedder()
        self.digest = hashlib.sha256(f"{cnn.digest}|{self.dlib.digest}".encode()).hexdigest()[:16]
        self.cnn_dim = cnn.dim
        self.dim = cnn.dim + DLIB_DIM

    def embed(self, crops: list[np.ndarray] | np.ndarray, batch_size: int = 256) -> np.ndarray:
        """N x dim: the CNN's embedding (of the crop resized to its 48 px) then dlib's 128-d."""
        if len(crops) == 0:
            return np.zeros((0, self.dim), np.float32)
        return np.hstack([self.cnn.embed(crops, batch_size), self.dlib.embed(crops)])
