"""Embedding worker: `python3 -m face_detector.embed_server KIND MODEL_PATH THREADS` (throttle.RemoteEmbedder).

Reads lists of crops as length-prefixed pickles on stdin, answers each with an
N x D float32 array (or an error string) on stdout; ends when stdin closes.
"""

from __future__ import annotations

import sys
from pathlib import Path

from face_detector.throttle import receive, send


def choose_recogniser(setting: str, people) -> str:
    """The recogniser kind for a world's people: `auto` picks hybrid only when a face is a photograph.

    The CNN alone is right on procedural faces (and fast, no start-up training of dlib views);
    dlib is what names photographed people, at 40-900 ms a crop in a worker process.
    """
    if setting != "auto":
        return setting
    return "hybrid" if any(person.face.image for person in people) else "cnn"


def make_embedder(kind: str, model_path: str, threads: int = 1):
    """The embedder of one kind: cnn (the project's CNN), dlib, or hybrid (both)."""
    from face_detector.embedding import DEFAULT_MODEL_PATH, FaceEmbedder

    if kind == "cnn":
        return FaceEmbedder(Path(model_path or DEFAULT_MODEL_PATH), threads=threads)
    from face_detector.dlib_embedding import DlibEmbedder, HybridEmbedder

    if kind == "dlib":
        return DlibEmbedder()
    if kind == "hybrid":
        return HybridEmbedder(FaceEmbedder(Path(model_path or DEFAULT_MODEL_PATH), threads=threads))
    raise ValueError(f"unknown embedder kind {kind!r} (cnn, dlib or hybrid)")


def main(argv: list[str]) -> int:
    stdin, stdout = sys.stdin.buffer, sys.stdout.buffer
    sys.stdout = sys.stderr  # nothing else may write to the answer pipe
    try:
        embedder = make_embedder(
            argv[0], argv[1] if len(argv) > 1 else "", int(argv[2]) if len(argv) > 2 else 1
        )
    except Exception as exc:  # reported to the parent, which raises it
        send(stdout, f"{type(exc).__name__}: {exc}")
        return 1
    send(stdout, "ready")
    while True:
        try:
            crops = receive(stdin)
        except EOFError:
            return 0
        try:
            send(stdout, embedder.embed(crops))
        except Exception as exc:  # one bad batch must not end the worker
            send(stdout, f"{type(exc).__name__}: {exc}")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
