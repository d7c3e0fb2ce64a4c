"""A sheet of generated faces with their attributes: `python3 -m erazem_world.face_sheet --out PNG`.

Twelve faces in a 4 x 3 grid (every hair colour / hairstyle pair three times
minus one, and Gargamel), so a reader can judge that identities differ and that
hair colour and style are visible.
"""

from __future__ import annotations

import argparse
import sys
from itertools import product
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from erazem_world.faces import generate_face  # noqa: E402
from erazem_world.world import HAIR_COLOURS, HAIRSTYLES  # noqa: E402

SHEET_COLUMNS, SHEET_ROWS = 4, 3


def sheet_faces(first_seed: int = 1) -> list[tuple[str, dict]]:
    """(caption, generate_face arguments) of the sheet's faces."""
    looks = list(product(HAIR_COLOURS, HAIRSTYLES))
    faces = []
    for k in range(SHEET_COLUMNS * SHEET_ROWS - 1):
        colour, style = looks[k % len(looks)]
        seed = first_seed + k
        faces.append((f"seed {seed}: {colour} {style}", dict(seed=seed, hair_colour=colour, hairstyle=style)))
    faces.append((f"seed {first_seed + 100}: gargamel", dict(seed=first_seed + 100, look="gargamel")))
    return faces


def draw_face_sheet(out: Path, size_px: int = 256) -> None:
    """Write the face sheet PNG to `out`."""
    fig, axes = plt.subplots(SHEET_ROWS, SHEET_COLUMNS, figsize=(2.4 * SHEET_COLUMNS, 2.6 * SHEET_ROWS))
    for ax, (caption, kwargs) in zip(axes.flat, sheet_faces()):
        ax.imshow(generate_face(size_px=size_px, **kwargs))
        ax.set_title(caption, fontsize=9)
        ax.axis("off")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=100)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, required=True, help="PNG to write")
    args = parser.parse_args(argv)
    draw_face_sheet(args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
