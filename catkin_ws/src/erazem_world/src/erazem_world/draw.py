"""Draw a world top-down to PNG: `python3 -m erazem_world.draw WORLD --out PNG`.

Walls and cubes as grey footprints, faces as a bar on the wall with an arrow
where they look and their id, rings as coloured annuli, cylinders as coloured
discs, the robot start as a circle with a heading arrow.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle, Polygon, Wedge  # noqa: E402

from erazem_world.faces import FACE_PICTURE_SIZE_M  # noqa: E402
from erazem_world.loader import load_world  # noqa: E402
from erazem_world.validation import ROBOT_RADIUS_M  # noqa: E402
from erazem_world.world import DISPLAY_RGB, World, WorldError  # noqa: E402

RING_DRAW_RADIUS_M = 0.085
FACE_ARROW_M = 0.3


def draw_world(world: World, out: Path, dpi: int = 110) -> None:
    """Write the top-down picture of `world` to `out` (PNG)."""
    fig, ax = plt.subplots(figsize=(9, 8))
    draw_world_on(ax, world)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=dpi)
    plt.close(fig)


def draw_world_on(ax, world: World) -> None:
    """Draw `world` top-down on a matplotlib axis (run plots draw paths over it)."""
    for wall in world.walls:
        ax.add_patch(Polygon(wall.corners(), closed=True, facecolor="0.55", edgecolor="0.2", lw=0.6))
    for cyl in world.cylinders:
        ax.add_patch(Circle((cyl.x, cyl.y), cyl.radius, facecolor=DISPLAY_RGB[cyl.colour], edgecolor="k"))
        ax.annotate(
            f"well {cyl.colour}", (cyl.x, cyl.y - cyl.radius - 0.04), ha="center", va="top", fontsize=7
        )
    for ring in world.rings:
        ax.add_patch(
            Wedge(
                (ring.x, ring.y),
                RING_DRAW_RADIUS_M,
                0,
                360,
                width=0.035,
                facecolor=DISPLAY_RGB[ring.colour],
                edgecolor="k",
                lw=0.5,
            )
        )
        ax.annotate(f"ring {ring.colour}", (ring.x, ring.y + 0.11), ha="center", va="bottom", fontsize=7)
    for person in world.people:
        _draw_face(ax, person, world.gargamel.likes)
    r = world.robot
    ax.add_patch(Circle((r.x, r.y), ROBOT_RADIUS_M, facecolor="none", edgecolor="tab:purple", lw=1.5))
    ax.arrow(r.x, r.y, 0.3 * math.cos(r.yaw), 0.3 * math.sin(r.yaw), width=0.02, color="tab:purple")
    ax.annotate("start", (r.x, r.y - ROBOT_RADIUS_M - 0.04), ha="center", va="top", color="tab:purple")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.margins(0.04)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    gargamel = world.gargamel
    prefs = gargamel.preferences or {}
    ax.set_title(
        f"world {world.name!r}: Gargamel likes {prefs.get('hair_colour')} {prefs.get('hairstyle')} hair, "
        f"accepts {', '.join(gargamel.likes) or 'nobody'}",
        fontsize=10,
    )


def _draw_face(ax, person, liked: tuple) -> None:
    dx, dy = math.cos(person.yaw), math.sin(person.yaw)
    half = FACE_PICTURE_SIZE_M / 2.0
    ax.plot(
        [person.x - half * dy, person.x + half * dy],
        [person.y + half * dx, person.y - half * dx],
        color="tab:red" if person.role == "gargamel" else "tab:orange",
        lw=4,
        solid_capstyle="butt",
    )
    ax.arrow(person.x, person.y, FACE_ARROW_M * dx, FACE_ARROW_M * dy, width=0.012, color="0.25")
    if person.role == "gargamel":
        label = "gargamel"
    else:
        label = f"{person.id}\n{person.hair_colour} {person.hairstyle}, {person.favourite_colour}"
        notes = [] if person.id in liked else ["rejected"]
        notes += [] if person.will_marry else ["won't marry"]
        label += f"\n({', '.join(notes)})" if notes else ""
    tip = FACE_ARROW_M + 0.04
    ha = "left" if dx > 0.5 else "right" if dx < -0.5 else "center"
    va = "bottom" if dy > 0.5 else "top" if dy < -0.5 else "center"
    ax.annotate(label, (person.x + tip * dx, person.y + tip * dy), ha=ha, va=va, fontsize=7, color="0.1")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("world", help="world name or path")
    parser.add_argument("--out", type=Path, required=True, help="PNG to write")
    args = parser.parse_args(argv)
    try:
        world = load_world(args.world)
    except WorldError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    draw_world(world, args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
