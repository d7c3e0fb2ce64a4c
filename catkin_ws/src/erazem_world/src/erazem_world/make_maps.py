"""Generate map_server maps from worlds: `python3 -m erazem_world.make_maps --all | --world NAME_OR_PATH`.

`make maps` runs `--all`: per `worlds/*.yaml`, `maps/<name>.pgm/.yaml` (5 cm, for everyone) and
`maps/<name>_25mm.pgm/.yaml` (the localiser's), regenerated only where the world file is newer
than its map (`--force` always).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from erazem_world.loader import load_world
from erazem_world.maps import (
    LOCALISATION_MAP_RESOLUTION_M,
    MAP_RESOLUTION_M,
    MAPS_DIR,
    ensure_map,
    map_cache_dir,
    write_map,
)
from erazem_world.world import WORLDS_DIR, WorldError


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    which = parser.add_mutually_exclusive_group(required=True)
    which.add_argument("--all", action="store_true", help=f"every world in {WORLDS_DIR}")
    which.add_argument("--world", action="append", help="a world name or path (repeatable)")
    parser.add_argument(
        "--maps-dir", type=Path, help=f"where the maps go (default {MAPS_DIR} for worlds there, else a cache)"
    )
    parser.add_argument("--force", action="store_true", help="regenerate even when up to date")
    args = parser.parse_args(argv)
    worlds = sorted(WORLDS_DIR.glob("*.yaml")) if args.all else args.world
    failed = False
    for name in worlds:
        try:
            world = load_world(name)
        except WorldError as exc:
            print(f"error: {exc}", file=sys.stderr)
            failed = True
            continue
        maps_dir = args.maps_dir or map_cache_dir(world)
        for resolution in (MAP_RESOLUTION_M, LOCALISATION_MAP_RESOLUTION_M):
            if args.force:
                path = write_map(world, maps_dir, resolution)
            else:
                path = ensure_map(world, maps_dir, resolution)
            print(f"{world.name}: {path}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
