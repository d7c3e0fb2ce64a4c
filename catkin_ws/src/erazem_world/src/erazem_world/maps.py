"""Static maps from worlds, as SLAM would have mapped the apartment beforehand.

Walls and cubes are occupied (their rotated footprints rasterised by the
centre rule: a cell is occupied when its centre lies in the footprint or the
wall's centre line crosses it, so faces are within half a cell of the real
ones and on average where they are, as in a map made from laser hits; the
overlap rule, every cell the footprint touches, made every wall up to a cell
fatter on each side and put generated worlds' faces 2.7 cm off on average,
which the localiser turned into 4-10 cm errors), the inside reachable
from the robot start (a 4-connected flood fill over non-occupied cells) is
free, everything else is unknown. Maps are written in map_server's format:
PGM 0 = occupied, 254 = free, 205 = unknown, with the YAML beside it.
"""

from __future__ import annotations

import hashlib
import math
import os
import tempfile
from pathlib import Path

import numpy as np
from scipy import ndimage

from erazem_geometry.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from erazem_world.world import WORLDS_DIR, Wall, World, WorldError

MAP_RESOLUTION_M = 0.05
LOCALISATION_MAP_RESOLUTION_M = 0.025
"""The localiser's own map of the same walls. At 5 cm a wall of 5-7 cm is one or two cells, so
its faces lie up to 2.5 cm from the real ones, and the localiser inherits that: replayed drives
of thin-walled worlds gave 2.8-3.3 cm mean error on the 5 cm map, 0.9-1.0 cm at 2.5 cm and the
same on a 1 cm map (bench/bench_localiser.py). The planner and everything else keep 5 cm."""
MAP_RASTER_RULE = "centre"
"""footprint_mask's rule for the maps; it is named in each map's YAML header, so a map of the
other rule counts as stale and is made again."""
MAP_MARGIN_M = 0.5
"""Unknown border around everything in the world, so no free cell lies on the image edge."""
MAPS_DIR = WORLDS_DIR.parent / "maps"

PGM_OCCUPIED = 0
PGM_FREE = 254
PGM_UNKNOWN = 205
OCCUPIED_THRESH = 0.65
FREE_THRESH = 0.196
_OVERLAP_EPS_M = 1e-4
"""Overlaps thinner than this do not count: a wall at yaw 1.5708 (not exactly pi/2) must not grow a cell."""


def footprint_mask(
    wall: Wall,
    origin_x: float,
    origin_y: float,
    shape: tuple[int, int],
    resolution: float,
    rule: str = "overlap",
) -> np.ndarray:
    """Cells (rows = y, cols = x from the origin corner) of the wall's footprint.

    rule "overlap": every cell whose square overlaps the footprint (separating-axis
    test of each cell square against the rotated rectangle on the four candidate
    axes: the grid's x and y, the wall's length and thickness directions). Its
    walls are up to a cell thicker on each side than the real ones (2.5 cm on
    average at 5 cm cells, unless a wall's faces lie on cell edges).
    rule "centre": every cell whose centre lies in the footprint, and every cell
    the wall's centre line crosses (so a wall thinner than a cell has no gaps):
    faces within half a cell of the real ones, on average where they are, as a
    map made from laser hits has them.
    """
    if rule not in ("overlap", "centre"):
        raise ValueError(f"rasterisation rule must be 'overlap' or 'centre', not {rule!r}")
    mask = np.zeros(shape, bool)
    corners = wall.corners()
    lo = np.floor((corners.min(axis=0) - [origin_x, origin_y]) / resolution).astype(int) - 1
    hi = np.ceil((corners.max(axis=0) - [origin_x, origin_y]) / resolution).astype(int) + 1
    c0, r0 = max(lo[0], 0), max(lo[1], 0)
    c1, r1 = min(hi[0], shape[1]), min(hi[1], shape[0])
    if c0 >= c1 or r0 >= r1:
        return mask
    cols, rows = np.meshgrid(np.arange(c0, c1), np.arange(r0, r1))
    px = origin_x + (cols + 0.5) * resolution - wall.x
    py = origin_y + (rows + 0.5) * resolution - wall.y
    half_cell = resolution / 2.0
    ux, uy = math.cos(wall.yaw), math.sin(wall.yaw)
    half_l, half_t = wall.length / 2.0, wall.thickness / 2.0
    reach_x = half_cell + half_l * abs(ux) + half_t * abs(uy)
    reach_y = half_cell + half_l * abs(uy) + half_t * abs(ux)
    cell_reach = half_cell * (abs(ux) + abs(uy))
    along, across = px * ux + py * uy, -px * uy + py * ux
    if rule == "centre":
        inside = (np.abs(along) <= half_l) & (np.abs(across) <= half_t)
        # closed across the line (a centre line on a cell edge marks the cells on both sides of
        # it), open along it (the wall's ends grow no cell)
        on_centre_line = (
            (
                np.abs(px)
                <= half_cell + half_l * abs(ux) + (_OVERLAP_EPS_M if abs(ux) < 0.5 else -_OVERLAP_EPS_M)
            )
            & (
                np.abs(py)
                <= half_cell + half_l * abs(uy) + (_OVERLAP_EPS_M if abs(uy) < 0.5 else -_OVERLAP_EPS_M)
            )
            & (np.abs(along) < half_l + cell_reach - _OVERLAP_EPS_M)
            & (np.abs(across) <= cell_reach + _OVERLAP_EPS_M)
        )
        mask[r0:r1, c0:c1] = inside | on_centre_line
        return mask
    overlap = (
        (np.abs(px) < reach_x - _OVERLAP_EPS_M)
        & (np.abs(py) < reach_y - _OVERLAP_EPS_M)
        & (np.abs(along) < half_l + cell_reach - _OVERLAP_EPS_M)
        & (np.abs(across) < half_t + cell_reach - _OVERLAP_EPS_M)
    )
    mask[r0:r1, c0:c1] = overlap
    return mask


def _world_bounds(world: World) -> tuple[np.ndarray, np.ndarray]:
    points = [w.corners() for w in world.walls]
    points.append(np.array([[world.robot.x, world.robot.y]]))
    points += [np.array([[p.x, p.y]]) for p in world.people]
    points += [np.array([[c.x, c.y]]) for c in world.cylinders]
    points += [np.array([[r.x, r.y]]) for r in world.rings]
    everything = np.vstack(points)
    return everything.min(axis=0), everything.max(axis=0)


def world_occupancy(
    world: World, resolution: float = MAP_RESOLUTION_M, rule: str = MAP_RASTER_RULE
) -> OccupancyGrid:
    """The static map of `world`: walls occupied (footprint_mask's `rule`), the inside reachable
    from the start free."""
    low, high = _world_bounds(world)
    origin = np.floor((low - MAP_MARGIN_M) / resolution) * resolution
    far = np.ceil((high + MAP_MARGIN_M) / resolution) * resolution
    width, height = (np.round((far - origin) / resolution)).astype(int)
    occupied = np.zeros((height, width), bool)
    for wall in world.walls:
        occupied |= footprint_mask(wall, origin[0], origin[1], (height, width), resolution, rule)
    start_col = int(math.floor((world.robot.x - origin[0]) / resolution))
    start_row = int(math.floor((world.robot.y - origin[1]) / resolution))
    if occupied[start_row, start_col]:
        raise WorldError(str(world.path), "robot", "start pose lies in an occupied map cell")
    regions, _ = ndimage.label(~occupied)
    free = regions == regions[start_row, start_col]
    data = np.full((height, width), UNKNOWN, np.int8)
    data[occupied] = OCCUPIED
    data[free] = FREE
    return OccupancyGrid(data, resolution, float(origin[0]), float(origin[1]), 0.0)


def grid_to_pgm(grid: OccupancyGrid) -> np.ndarray:
    """map_server trinary image of a grid (uint8, row 0 = the top of the map)."""
    image = np.full(grid.data.shape, PGM_UNKNOWN, np.uint8)
    image[grid.occupied_mask] = PGM_OCCUPIED
    image[grid.free_mask] = PGM_FREE
    return image[::-1]


def write_pgm(path: Path, image: np.ndarray) -> None:
    """Binary (P5) PGM, the format map_server reads."""
    height, width = image.shape
    with open(path, "wb") as stream:
        stream.write(f"P5\n{width} {height}\n255\n".encode("ascii"))
        stream.write(np.ascontiguousarray(image, np.uint8).tobytes())


def map_yaml_text(image_name: str, grid: OccupancyGrid, source: str) -> str:
    """The map_server YAML describing a PGM written by `write_map`."""
    return (
        f"{_header(source)}\n"
        f"image: {image_name}\n"
        f"resolution: {grid.resolution}\n"
        f"origin: [{grid.origin_x:.6f}, {grid.origin_y:.6f}, 0.0]\n"
        "negate: 0\n"
        f"occupied_thresh: {OCCUPIED_THRESH}\n"
        f"free_thresh: {FREE_THRESH}\n"
    )


def _header(source: str) -> str:
    """The first line of a map's YAML: who made it, by which rule, from which world."""
    return f"# generated by erazem_world.maps ({MAP_RASTER_RULE} rule) from {source}"


def _atomic_write(path: Path, writer) -> None:
    """Write through a temporary file beside `path`, so concurrent readers never see half a map."""
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    os.close(handle)
    try:
        writer(Path(temporary))
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)


def map_stem(world: World, resolution: float = MAP_RESOLUTION_M) -> str:
    """File name (no suffix) of `world`'s map at `resolution`: `<name>` at the standard 5 cm,
    `<name>_<mm>mm` otherwise (maps/default_25mm.yaml is the localiser's)."""
    if math.isclose(resolution, MAP_RESOLUTION_M):
        return world.name
    millimetres = resolution * 1000.0
    return f"{world.name}_{millimetres:g}mm"


def write_map(world: World, maps_dir: Path = MAPS_DIR, resolution: float = MAP_RESOLUTION_M) -> Path:
    """Write `maps_dir/<stem>.pgm` and `.yaml` for `world` at `resolution` (`map_stem`); return
    the YAML path."""
    if not resolution > 0.0:
        raise ValueError(f"map resolution must be positive, not {resolution!r}")
    maps_dir = Path(maps_dir)
    maps_dir.mkdir(parents=True, exist_ok=True)
    grid = world_occupancy(world, resolution)
    stem = map_stem(world, resolution)
    pgm_path = maps_dir / f"{stem}.pgm"
    yaml_path = maps_dir / f"{stem}.yaml"
    _atomic_write(pgm_path, lambda p: write_pgm(p, grid_to_pgm(grid)))
    text = map_yaml_text(pgm_path.name, grid, _source_label(world))
    _atomic_write(yaml_path, lambda p: p.write_text(text))
    return yaml_path


def _source_label(world: World) -> str:
    path = Path(world.path).resolve()
    try:
        return str(path.relative_to(WORLDS_DIR.parent))
    except ValueError:
        return str(path)


def map_cache_dir(world: World) -> Path:
    """Where `ensure_map` keeps the map of `world`.

    Worlds of the repository (worlds/*.yaml) have theirs in maps/ (committed);
    a world given by any other path gets one in the user's cache, named after
    the world and a hash of its path, so the repository stays clean and two
    worlds of the same name do not overwrite each other's map.
    """
    path = Path(world.path).resolve()
    if path.parent == WORLDS_DIR.resolve():
        return MAPS_DIR
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "erazem" / "maps"
    return cache / hashlib.sha1(str(path).encode()).hexdigest()[:12]


def ensure_map(world: World, maps_dir: Path | None = None, resolution: float = MAP_RESOLUTION_M) -> Path:
    """The map YAML of `world` at `resolution`, (re)generated when missing, older than the world
    file, of another world or made by another rasterisation rule.

    `maps_dir` defaults to `map_cache_dir(world)`.
    """
    yaml_path = Path(maps_dir or map_cache_dir(world)) / f"{map_stem(world, resolution)}.yaml"
    pgm_path = yaml_path.with_suffix(".pgm")
    if yaml_path.exists() and pgm_path.exists():
        map_time = min(yaml_path.stat().st_mtime, pgm_path.stat().st_mtime)
        first_line = yaml_path.read_text().split("\n", 1)[0]
        same_source = first_line == _header(_source_label(world))
        if same_source and map_time >= Path(world.path).stat().st_mtime:
            return yaml_path
    return write_map(world, yaml_path.parent, resolution)
