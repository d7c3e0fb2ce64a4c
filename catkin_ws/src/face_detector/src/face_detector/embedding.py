"""Small CNNs that map a face crop to an L2-normalised embedding (128-d each).

Trained with a triplet loss on many procedural identities (see train.py), so
that crops of one person lie close together and of different people far
apart; a per-world linear SVM then separates that world's people. Crops are
standardised per image (mean and spread over all channels), which removes the
room's brightness and contrast but keeps colour ratios such as hair colour.

A model file holds one or more such networks (members, trained separately:
train.py --add-member); the embedding is their unit embeddings side by side,
divided by sqrt(members), so it is a unit vector whose squared distances are
the members' mean squared distance. Two members name held-out renders better
than either alone (README, faces).
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import cv2
import numpy as np
import torch
from torch import nn

INPUT_PX = 48
EMBEDDING_DIM = 128
DEFAULT_MODEL_PATH = Path(__file__).resolve().parents[2] / "models" / "face_embedding.pt"


class ModelFileError(RuntimeError):
    """A model file is missing, unreadable or does not fit the network."""


def _block(cin: int, cout: int) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True)
    )


class FaceEmbeddingNet(nn.Module):
    """48 x 48 RGB crop -> 128-d unit vector (about 0.3 M parameters)."""

    def __init__(self, width: int = 16):
        super().__init__()
        self.features = nn.Sequential(
            _block(3, width),
            nn.MaxPool2d(2),  # 24
            _block(width, 2 * width),
            nn.MaxPool2d(2),  # 12
            _block(2 * width, 4 * width),
            _block(4 * width, 4 * width),
            nn.MaxPool2d(2),  # 6
            _block(4 * width, 8 * width),
            nn.AdaptiveAvgPool2d(1),
        )
        self.head = nn.Linear(8 * width, EMBEDDING_DIM)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return nn.functional.normalize(self.head(self.features(x).flatten(1)), dim=1)


class FaceEmbeddingEnsemble(nn.Module):
    """Members' unit embeddings side by side / sqrt(members): members x 128-d, unit length."""

    def __init__(self, members: list[FaceEmbeddingNet]):
        super().__init__()
        if not members:
            raise ValueError("an embedding ensemble needs at least one network")
        self.members = nn.ModuleList(members)

    @property
    def dim(self) -> int:
        return EMBEDDING_DIM * len(self.members)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.cat([member(x) for member in self.members], dim=1) / math.sqrt(len(self.members))


def to_tensor(crops: list[np.ndarray] | np.ndarray) -> torch.Tensor:
    """RGB uint8 crops (any square size) -> standardised N x 3 x 48 x 48 float tensor."""
    batch = np.stack(
        [
            crop
            if crop.shape[:2] == (INPUT_PX, INPUT_PX)
            else cv2.resize(
                crop,
                (INPUT_PX, INPUT_PX),
                interpolation=cv2.INTER_AREA if crop.shape[0] > INPUT_PX else cv2.INTER_LINEAR,
            )
            for crop in crops
        ]
    ).astype(np.float32)
    mean = batch.mean(axis=(1, 2, 3), keepdims=True)
    std = batch.std(axis=(1, 2, 3), keepdims=True) + 1.0
    return torch.from_numpy(((batch - mean) / std).transpose(0, 3, 1, 2).copy())


def file_digest(path: Path) -> str:
    """Short SHA-256 of a file's bytes (identifies which weights an SVM was trained on)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


class FaceEmbedder:
    """Loads the trained network once and embeds batches of crops."""

    input_px = INPUT_PX
    name = "cnn"

    def __init__(self, model_path: Path = DEFAULT_MODEL_PATH, threads: int | None = None):
        self.model_path = Path(model_path)
        if threads:
            torch.set_num_threads(threads)
        self.net = load_network(self.model_path)
        self.dim = self.net.dim
        self.digest = file_digest(self.model_path)

    def embed(self, crops: list[np.ndarray] | np.ndarray, batch_size: int = 256) -> np.ndarray:
        """N x dim float32 embeddings of RGB uint8 crops."""
        if len(crops) == 0:
            return np.zeros((0, self.dim), np.float32)
        out = []
        with torch.inference_mode():
            for start in range(0, len(crops), batch_size):
                out.append(self.net(to_tensor(crops[start : start + batch_size])).numpy())
        return np.concatenate(out).astype(np.float32)


def save_network(nets: list[FaceEmbeddingNet], path: Path, widths: list[int]) -> None:
    """The members' weights and the widths they need, as plain tensors (loadable with weights_only=True)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    members = [
        {
            "width": torch.tensor(width),
            "state_dict": {k: v.detach().cpu() for k, v in net.state_dict().items()},
        }
        for net, width in zip(nets, widths)
    ]
    tmp = path.with_suffix(".tmp")
    torch.save({"members": members}, tmp)
    tmp.replace(path)


def load_members(path: Path) -> list[tuple[FaceEmbeddingNet, int]]:
    """(network, width) of every member in a model file (a file of one network, the first format, too)."""
    blob = torch.load(path, map_location="cpu", weights_only=True)
    out = []
    for member in blob["members"] if "members" in blob else [blob]:
        net = FaceEmbeddingNet(int(member["width"]))
        net.load_state_dict(member["state_dict"])
        out.append((net.eval(), int(member["width"])))
    return out


def load_network(path: Path) -> FaceEmbeddingEnsemble:
    """The trained members in eval mode; ModelFileError naming the file when it cannot be used."""
    path = Path(path)
    if not path.is_file():
        raise ModelFileError(
            f"face embedding model {path} is missing; train it with `make models-faces` "
            "(python3 -m face_detector.train)"
        )
    try:
        members = load_members(path)
    except Exception as exc:  # torch raises many types for a corrupt or foreign file
        raise ModelFileError(
            f"face embedding model {path} is corrupt or not a FaceEmbeddingNet: {exc}"
        ) from exc
    return FaceEmbeddingEnsemble([net for net, _ in members]).eval()
