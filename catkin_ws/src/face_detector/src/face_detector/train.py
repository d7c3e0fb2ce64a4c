"""Train the face embedding CNN, then the per-world SVM: `python3 -m face_detector.train --world NAME`.

The CNN learns from procedural identities (erazem_world.faces.generate_face,
seeds 100000 and up, none of them in a world) seen through
augment.camera_view: perspective, distance, light, blur and noise as the
Kinect sees pictures on walls. Batches hold P identities x K views; the loss
is the batch-hard triplet loss (margin 0.2) on unit embeddings. The weights
go to models/face_embedding.pt (`--add-member` appends the new network to the
members already in the file: the committed model is the defaults, then a
member with `--add-member --identities 1200 --steps 3000 --refresh`, as
`make models-faces` runs); then the world's recogniser (its gallery views,
embedded) is built and cached (recognition.load_or_train). `--skip-cnn`
rebuilds only the recogniser.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import torch

from erazem_world.faces import generate_face
from erazem_world.gallery import face_gallery
from erazem_world.loader import load_world
from face_detector.augment import ViewRanges, camera_view
from face_detector.embed_server import make_embedder
from face_detector.embedding import (
    DEFAULT_MODEL_PATH,
    INPUT_PX,
    FaceEmbeddingNet,
    load_members,
    save_network,
    to_tensor,
)
from face_detector.recognition import RecogniserSettings, default_cache_dir, load_or_train

TRAIN_SEED_BASE = 100_000
GARGAMEL_LOOK_EVERY = 8  # every n-th training identity has Gargamel's look


def training_pictures(count: int, size_px: int) -> list[np.ndarray]:
    """Pictures of `count` procedural identities that appear in no world."""
    return [
        generate_face(
            TRAIN_SEED_BASE + i, look="gargamel" if i % GARGAMEL_LOOK_EVERY == 0 else "woman", size_px=size_px
        )
        for i in range(count)
    ]


def view_pool(pictures: list[np.ndarray], per_identity: int, rng: np.random.Generator) -> np.ndarray:
    """identities x per_identity x 48 x 48 x 3 uint8 camera views."""
    ranges = ViewRanges()
    return np.stack(
        [np.stack([camera_view(p, rng, INPUT_PX, ranges) for _ in range(per_identity)]) for p in pictures]
    )


def batch_hard_triplet_loss(embeddings: torch.Tensor, labels: torch.Tensor, margin: float) -> tuple:
    """Mean over anchors of max(0, hardest positive distance - hardest negative distance + margin)."""
    distances = torch.cdist(embeddings, embeddings)
    same = labels[:, None] == labels[None, :]
    hardest_positive = (distances * same).max(dim=1).values
    hardest_negative = distances.masked_fill(same, float("inf")).min(dim=1).values
    losses = torch.relu(hardest_positive - hardest_negative + margin)
    return losses.mean(), float((losses == 0).float().mean())


def train_cnn(args: argparse.Namespace) -> None:
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    started = time.monotonic()
    pictures = training_pictures(args.identities, args.picture_px)
    print(f"[train] {len(pictures)} identities drawn in {time.monotonic() - started:.0f} s", flush=True)
    pool = view_pool(pictures, args.views, rng)
    print(f"[train] {pool.shape[0] * pool.shape[1]} views in {time.monotonic() - started:.0f} s", flush=True)
    net = FaceEmbeddingNet(args.width)
    optimiser = torch.optim.AdamW(net.parameters(), lr=args.lr, weight_decay=1e-4)
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimiser, max_lr=args.lr, total_steps=args.steps)
    identities, per = pool.shape[0], pool.shape[1]
    net.train()
    for step in range(1, args.steps + 1):
        if args.refresh and step == args.steps // 2:
            pool = view_pool(pictures, args.views, rng)
        ids = rng.choice(identities, size=args.batch_identities, replace=False)
        picks = np.stack([rng.choice(per, size=args.batch_views, replace=False) for _ in ids])
        crops = pool[ids[:, None], picks].reshape(-1, INPUT_PX, INPUT_PX, 3)
        labels = torch.from_numpy(np.repeat(ids, args.batch_views))
        loss, satisfied = batch_hard_triplet_loss(net(to_tensor(crops)), labels, args.margin)
        loss_value = float(loss.detach())
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        schedule.step()
        if step % 50 == 0 or step == args.steps:
            print(
                f"[train] step {step}/{args.steps} loss {loss_value:.4f} "
                f"triplets satisfied {satisfied:.2f} ({time.monotonic() - started:.0f} s)",
                flush=True,
            )
    members = load_members(args.model) if args.add_member else []
    nets, widths = [m for m, _ in members] + [net.eval()], [w for _, w in members] + [args.width]
    save_network(nets, args.model, widths)
    print(f"[train] wrote {args.model} ({args.model.stat().st_size / 1e6:.2f} MB)", flush=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--world", default="default", help="world name or path whose SVM to train")
    parser.add_argument("--model", type=Path, default=DEFAULT_MODEL_PATH, help="CNN weights file")
    parser.add_argument("--cache-dir", type=Path, default=None, help="SVM cache folder (default $ROS_HOME)")
    parser.add_argument(
        "--skip-cnn", action="store_true", help="keep the CNN weights, build the recogniser only"
    )
    parser.add_argument(
        "--add-member", action="store_true", help="append the new network to the members already in --model"
    )
    parser.add_argument(
        "--recogniser",
        choices=["hybrid", "cnn"],
        default="hybrid",
        help="which recogniser to build and cache",
    )
    parser.add_argument("--identities", type=int, default=320)
    parser.add_argument("--views", type=int, default=12, help="views per identity in the pool")
    parser.add_argument("--picture-px", type=int, default=128)
    parser.add_argument("--steps", type=int, default=600)
    parser.add_argument("--batch-identities", type=int, default=24)
    parser.add_argument("--batch-views", type=int, default=4)
    parser.add_argument("--margin", type=float, default=0.2, help="triplet loss margin")
    parser.add_argument("--lr", type=float, default=3e-3)
    parser.add_argument("--width", type=int, default=16, help="channels of the first conv layer")
    parser.add_argument("--refresh", action="store_true", help="redraw the view pool half-way")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=1, help="torch threads (1 is the most efficient here)")
    args = parser.parse_args(argv)
    if not args.skip_cnn:
        train_cnn(args)
    started = time.monotonic()
    world = load_world(args.world)
    embedder = make_embedder(args.recogniser, str(args.model), args.threads)
    gallery = face_gallery(world, size_px=RecogniserSettings().picture_px)
    cache_dir = args.cache_dir or default_cache_dir()
    recogniser, _ = load_or_train(gallery, embedder, cache_dir, retrain=True)
    print(
        f"[train] {args.recogniser} recogniser for world {world.name!r} ({len(gallery)} people) in {time.monotonic() - started:.0f} s: "
        + ", ".join(
            f"{k} {v:.3f}" if isinstance(v, float) else f"{k} {v}" for k, v in recogniser.stats.items()
        ),
        flush=True,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
