"""Slow embeddings on a throttled subset of detections, off the detection thread.

dlib's descriptor costs 40-900 ms per crop on the shared 2-core machine and
holds Python's GIL while it runs, so it cannot share the node's process with
10 Hz detection. `RemoteEmbedder` runs the embedder in a child process
(`python3 -m face_detector.embed_server`) and talks to it over pipes; a
thread waiting on the pipe does not block the detection callback.
`FaceTracks` groups a frame's faces by position into tracks and keeps, per
track, the best crop seen since its last embedding (`EmbeddingQueue`, between
the node's detection callback and its embedding thread, scores a crop by its
Haar box edge: the nearest view has the most pixels, and the "sharpest"
crop by Laplacian variance turned out to favour too-tight duplicate boxes,
which dlib then calls `unknown`); every `period_s`
that crop is handed to the embedder and the others go out with the track's
label: the majority of its embedded verdicts so far (`unknown` before the
first, which the robustifier's vote ignores while anything else is voted).
"""

from __future__ import annotations

import os
import pickle
import struct
import subprocess
import sys
import threading
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, BinaryIO

import cv2
import numpy as np

if TYPE_CHECKING:
    from face_detector.pipeline import FaceObservation

_HEADER = struct.Struct("<Q")
UNKNOWN = "unknown"


def sharpness(crop: np.ndarray) -> float:
    """Variance of the Laplacian of the grey crop: blur and a far (upscaled) face lower it."""
    grey = cv2.cvtColor(crop, cv2.COLOR_RGB2GRAY) if crop.ndim == 3 else crop
    return float(cv2.Laplacian(grey, cv2.CV_32F).var())


@dataclass
class _Track:
    xy: np.ndarray
    last_seen: float
    last_embedded: float = -np.inf
    best: tuple[float, Any, Any] | None = None  # (score, crops, item)
    votes: Counter = field(default_factory=Counter)  # embedded verdicts other than `unknown`

    @property
    def label(self) -> str:
        """The most frequent embedded verdict, `unknown` before any."""
        return self.votes.most_common(1)[0][0] if self.votes else UNKNOWN


@dataclass
class FaceTracks:
    """Faces seen in successive frames, grouped by map position."""

    radius_m: float = 0.5  # a face this close to a track's position is that track's
    period_s: float = 0.5  # at most one embedding per track this often
    timeout_s: float = 3.0  # a track not seen for this long is forgotten (its candidate released)
    tracks: list[_Track] = field(default_factory=list)

    def offer(
        self,
        xy: tuple[float, float],
        crop: np.ndarray | list[np.ndarray],
        item: Any,
        now: float,
        score: float | None = None,
    ) -> list[tuple[Any, str]]:
        """Add a face with its crop (or crops, pipeline.classifier_crops); `score`: higher is better,
        default the sharpness of its (first) crop. Returns (item, track label) of the items that will
        not be embedded (publish them now)."""
        released = self._expire(now)
        xy = np.asarray(xy, float)
        track = min(self.tracks, key=lambda t: float(np.linalg.norm(t.xy - xy)), default=None)
        if track is None or np.linalg.norm(track.xy - xy) > self.radius_m:
            track = _Track(xy, now)
            self.tracks.append(track)
        track.xy, track.last_seen = 0.7 * track.xy + 0.3 * xy, now
        if score is None:
            score = sharpness(crop if isinstance(crop, np.ndarray) else crop[0])
        if track.best is None or score > track.best[0]:
            if track.best is not None:
                released.append((track.best[2], track.label))
            track.best = (score, crop, item)
        else:
            released.append((item, track.label))
        return released

    def take_due(self, now: float) -> tuple[list[tuple[Any, Any, _Track]], list[tuple[Any, str]]]:
        """(crop or crops, item, track) of every track whose turn has come, and (item, label) of expired tracks."""
        released = self._expire(now)
        due = []
        for track in self.tracks:
            if track.best is not None and now - track.last_embedded >= self.period_s:
                due.append((track.best[1], track.best[2], track))
                track.best, track.last_embedded = None, now
        return due, released

    @staticmethod
    def vote(track: _Track, label: str) -> str:
        """Record an embedded verdict; returns the track's label after it."""
        if label != UNKNOWN:
            track.votes[label] += 1
        return track.label

    def _expire(self, now: float) -> list[tuple[Any, str]]:
        old = [t for t in self.tracks if now - t.last_seen > self.timeout_s]
        self.tracks = [t for t in self.tracks if now - t.last_seen <= self.timeout_s]
        return [(t.best[2], t.label) for t in old if t.best is not None]


def send(stream: BinaryIO, obj: Any) -> None:
    """One length-prefixed pickle."""
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    stream.write(_HEADER.pack(len(data)) + data)
    stream.flush()


def receive(stream: BinaryIO) -> Any:
    """The next length-prefixed pickle; EOFError when the other side closed."""
    header = stream.read(_HEADER.size)
    if len(header) < _HEADER.size:
        raise EOFError("embedding worker closed its pipe")
    (size,) = _HEADER.unpack(header)
    return pickle.loads(stream.read(size))


class RemoteEmbedder:
    """An embedder (`kind`: cnn, dlib or hybrid) in a child process, with the embedder interface."""

    def __init__(self, kind: str, model_path: str, input_px: int, digest: str, threads: int = 1):
        env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
        self.process = subprocess.Popen(
            [sys.executable, "-m", "face_detector.embed_server", kind, model_path, str(threads)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            env=env,
        )
        self.input_px, self.digest, self.name = input_px, digest, f"{kind} (worker process)"
        ready = receive(self.process.stdout)
        if ready != "ready":
            raise RuntimeError(f"embedding worker failed to start: {ready}")

    def embed(self, crops: list[np.ndarray] | np.ndarray, batch_size: int = 0) -> np.ndarray:
        """Blocks (without the GIL) until the worker has embedded the crops."""
        send(self.process.stdin, [np.ascontiguousarray(c) for c in crops])
        result = receive(self.process.stdout)
        if isinstance(result, str):
            raise RuntimeError(f"embedding worker: {result}")
        return result

    def close(self) -> None:
        """Ends the worker (closing its stdin ends its loop)."""
        if self.process.poll() is None:
            self.process.stdin.close()
            try:
                self.process.wait(timeout=5.0)
            except subprocess.TimeoutExpired:
                self.process.kill()


def verdicts(due: list, embed, classify, crops_per_face: int) -> tuple[list[tuple[str, float]], str]:
    """(label, margin) of each due track's crops (`FaceTracks.take_due`) through `embed` and
    `classify`, and "" -- or every one `unknown` and what failed: a failed embedding must not end
    the embedding thread, its crops go out unlabelled."""
    try:
        embeddings = embed([crop for crops, _, _ in due for crop in crops])
        return classify(embeddings, crops_per_face), ""
    except Exception as exc:  # noqa: BLE001 - any failure of the worker or the classifier
        return [(UNKNOWN, float("nan"))] * len(due), str(exc)


class EmbeddingQueue:
    """Faces on their way from the detection callback to the embedding thread (hybrid recogniser).

    The callback `offer`s every localised face of a frame; per track the largest crop waits
    for the worker and the other faces come back at once, with their track's label. The
    embedding thread takes the faces whose turn has come (`take_due`, with the faces of
    tracks that timed out, to publish at once) and `label`s them through the worker: each
    gets its own verdict, which also votes for its track's label. Thread-safe; a face is
    handed back as (frame, face), `frame` being whatever the node needs to publish it.
    """

    def __init__(self, tracks: FaceTracks, embed: Callable, classify: Callable, crops_per_face: int) -> None:
        self.tracks, self.lock = tracks, threading.Lock()
        self.embed, self.classify, self.crops_per_face = embed, classify, crops_per_face

    def offer(self, frame: Any, face: FaceObservation, now: float) -> list[tuple[Any, FaceObservation]]:
        """Queue a face scored by its box edge (the nearest view has the most pixels); the faces
        to publish now, each labelled with its track's verdict."""
        with self.lock:
            released = self.tracks.offer(
                face.position[:2], face.classifier_crops, (frame, face), now, face.box.w
            )
        return _with_track_labels(released)

    def take_due(self, now: float) -> tuple[list, list[tuple[Any, FaceObservation]]]:
        """(the faces to embed now, for `label`; the faces of expired tracks, labelled, to publish now)."""
        with self.lock:
            due, released = self.tracks.take_due(now)
        return due, _with_track_labels(released)

    def label(self, due: list) -> tuple[list[tuple[Any, FaceObservation]], str]:
        """Embed and classify the due faces (blocks on the worker, not on the lock): each with its
        own verdict and margin, and what failed ("" if nothing; then every one is `unknown`)."""
        verdict, error = verdicts(due, self.embed, self.classify, self.crops_per_face)
        labelled = []
        for (_, (frame, face), track), (label, margin) in zip(due, verdict):
            with self.lock:
                self.tracks.vote(track, label)
            face.label, face.margin = label, margin  # its own verdict, not the track's
            labelled.append((frame, face))
        return labelled, error


def _with_track_labels(released: list[tuple[Any, str]]) -> list[tuple[Any, FaceObservation]]:
    """FaceTracks' released ((frame, face), track label) as (frame, face) with the label set."""
    for (_, face), label in released:
        face.label = label
    return [item for item, _ in released]
