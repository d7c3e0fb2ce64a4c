"""Cylinder detection in one coloured point cloud (docs/perception.md).

The cloud (already in the map frame, z up) is cropped to the sensor's useful
range and the height band where cylinders stand, points on the static map's
walls are dropped (the robot knows its map; wells stand free), the rest is
voxel-downsampled with PCL, and its planes (floor, walls, cube faces) are removed by repeated RANSAC with
the normal-plane model until the largest plane left is small. One cylinder is
then fitted (PCL's SACMODEL_CYLINDER with radius limits) and accepted only
with enough inliers, a vertical axis, a tall enough inlier span and its axis
behind the seen surface (a convex side facing the camera), and only when its
inliers are shaped like a cylinder's visible side: a wide enough arc around
the axis, more curved than a straight strip, not two planes meeting at an edge
(`shape_of_fit`: slivers of cube faces left beside the map's margin were fitted
as wells when the localiser was a few centimetres off). Its colour is the
mean colour of the full-resolution points on the fitted surface (python-pcl
drops the rgb field, so colours stay in numpy). No ROS here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
import pcl

from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.walls import push_off_walls

POINTFIELD_FLOAT32 = 7  # sensor_msgs/PointField.FLOAT32


@dataclass(frozen=True)
class CylinderParams:
    """Tuning of the cylinder detector; config/cylinder_detector.yaml documents each value."""

    max_distance_m: float = 2.8
    wall_margin_m: float = 0.08
    min_height_m: float = 0.03
    max_height_m: float = 0.55
    max_points: int = 400000
    voxel_leaf_m: float = 0.02
    normal_ksearch: int = 30
    plane_normal_weight: float = 0.1
    plane_max_iterations: int = 100
    plane_distance_m: float = 0.02
    max_planes: int = 6
    min_plane_points: int = 150
    min_plane_extent_m: float = 0.3
    cylinder_normal_weight: float = 0.1
    cylinder_max_iterations: int = 1500
    cylinder_distance_m: float = 0.02
    min_radius_m: float = 0.08
    max_radius_m: float = 0.17
    min_points: int = 40
    min_inliers: int = 40
    min_inlier_fraction: float = 0.3
    max_axis_tilt_deg: float = 15.0
    min_height_span_m: float = 0.15
    min_arc_deg: float = 28.0
    min_curvature_ratio: float = 1.0
    two_planes_min_arc_deg: float = 60.0
    max_two_planes_ratio: float = 0.5
    colour_distance_m: float = 0.02
    max_cylinders: int = 2
    cylinder_clearance_m: float = 0.05

    @classmethod
    def from_dict(cls, values: dict) -> CylinderParams:
        """From a parameter dictionary (unknown keys are an error, naming the key)."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"unknown cylinder detector parameters: {unknown}")
        return cls(**values)


@dataclass
class CylinderCandidate:
    """One detected cylinder in one cloud (map frame)."""

    centre: np.ndarray  # (x, y, z): axis point at the middle of the inliers' height span
    radius_m: float
    axis: np.ndarray  # unit direction of the axis (z >= 0)
    inliers: int  # RANSAC inliers in the downsampled cloud
    height_span_m: float
    mean_rgb: np.ndarray  # 0..255


@dataclass(frozen=True)
class FitShape:
    """How a fit's inliers lie around its axis, seen from above (map frame)."""

    arc_deg: float  # angle the inliers span around the axis
    circle_rms_m: float  # distance of the inliers from the fitted circle
    line_rms_m: float  # distance from the one straight line that fits them best
    two_lines_rms_m: float  # from the best pair of lines, split by angle around the axis

    def rejection(self, params: CylinderParams) -> str | None:
        """Why these inliers are not a cylinder's side, or None when they are."""
        if self.arc_deg < params.min_arc_deg:
            return f"arc of {self.arc_deg:.0f} deg (< {params.min_arc_deg:.0f}): a sliver"
        if self.line_rms_m < params.min_curvature_ratio * self.circle_rms_m:
            return "a straight line fits the inliers as well as the circle: a flat face"
        if (
            self.arc_deg >= params.two_planes_min_arc_deg
            and self.two_lines_rms_m < params.max_two_planes_ratio * self.circle_rms_m
        ):
            return "two lines fit the inliers far better than the circle: two planes at an edge"
        return None


def _line_sum_of_squares(points: np.ndarray) -> float:
    """Sum of squared distances of 2-D points from their best-fitting line (total least squares)."""
    if len(points) < 3:
        return 0.0
    return float(np.linalg.svd(points - points.mean(axis=0), compute_uv=False)[-1] ** 2)


def shape_of_fit(inliers: np.ndarray, centre_xy, radius: float, viewpoint_xy) -> FitShape:
    """The arc, circle, line and two-line residuals of a fit's inliers (N x 3, map frame).

    Angles are taken about the axis relative to the direction of the viewpoint, so the
    arc does not wrap. The two-line split is sought over 40 cuts in angle order, each part
    keeping at least a tenth of the points (a corner's two faces).
    """
    xy = np.asarray(inliers, dtype=float)[:, :2] - np.asarray(centre_xy, dtype=float)[:2]
    view = math.atan2(viewpoint_xy[1] - centre_xy[1], viewpoint_xy[0] - centre_xy[0])
    angle = (np.arctan2(xy[:, 1], xy[:, 0]) - view + math.pi) % (2.0 * math.pi) - math.pi
    ordered = xy[np.argsort(angle)]
    n = len(ordered)
    one_line = _line_sum_of_squares(ordered)
    smallest = max(3, n // 10)
    two_lines = min(
        [one_line]
        + [
            _line_sum_of_squares(ordered[:cut]) + _line_sum_of_squares(ordered[cut:])
            for cut in range(smallest, n - smallest + 1, max(1, n // 40))
        ]
    )
    return FitShape(
        arc_deg=math.degrees(float(angle.max() - angle.min())) if n else 0.0,
        circle_rms_m=float(np.sqrt(np.mean((np.hypot(xy[:, 0], xy[:, 1]) - radius) ** 2))) if n else 0.0,
        line_rms_m=math.sqrt(one_line / max(n, 1)),
        two_lines_rms_m=math.sqrt(two_lines / max(n, 1)),
    )


def cloud_arrays(data: bytes, fields_info, point_step: int, n_points: int) -> tuple[np.ndarray, np.ndarray]:
    """xyz (N x 3 float32) and rgb (N x 3 uint8) from PointCloud2 bytes; non-finite points dropped.

    `fields_info` is a list of (name, offset, datatype) like PointCloud2.fields;
    x, y, z must be FLOAT32, rgb is PCL's packed float (0x00RRGGBB).
    """
    by_name = {name: (offset, datatype) for name, offset, datatype in fields_info}
    for axis in ("x", "y", "z"):
        if axis not in by_name:
            raise ValueError(f"point cloud has no '{axis}' field (fields: {sorted(by_name)})")
        if by_name[axis][1] != POINTFIELD_FLOAT32:
            raise ValueError(f"point cloud field '{axis}' is not FLOAT32")
    if point_step <= 0 or n_points < 0 or len(data) < point_step * n_points:
        raise ValueError(f"point cloud holds {len(data)} bytes, expected {n_points} x {point_step}")
    for name, (offset, _) in by_name.items():
        if name in ("x", "y", "z", "rgb") and not 0 <= offset <= point_step - 4:
            raise ValueError(
                f"point cloud field '{name}' at offset {offset} does not fit a {point_step}-byte point"
            )
    names = ["x", "y", "z"] + (["rgb"] if "rgb" in by_name else [])
    dtype = np.dtype(
        {
            "names": names,
            "formats": ["<f4"] * 3 + (["<u4"] if "rgb" in by_name else []),
            "offsets": [by_name[n][0] for n in names],
            "itemsize": point_step,
        }
    )
    array = np.frombuffer(data, dtype=dtype, count=n_points)
    xyz = np.stack([array["x"], array["y"], array["z"]], axis=1)
    finite = np.all(np.isfinite(xyz), axis=1)
    if "rgb" in by_name:
        packed = array["rgb"][finite]
        rgb = np.stack([(packed >> 16) & 0xFF, (packed >> 8) & 0xFF, packed & 0xFF], axis=1).astype(np.uint8)
    else:
        rgb = np.zeros((int(finite.sum()), 3), dtype=np.uint8)
    return xyz[finite], rgb


def _pcl_cloud(points: np.ndarray) -> pcl.PointCloud:
    cloud = pcl.PointCloud()
    cloud.from_array(np.ascontiguousarray(points, dtype=np.float32))
    return cloud


def _segmenter(
    cloud: pcl.PointCloud, model: int, weight: float, iterations: int, threshold: float, ksearch: int
):
    segmenter = cloud.make_segmenter_normals(ksearch=ksearch)
    segmenter.set_optimize_coefficients(True)
    segmenter.set_model_type(model)
    segmenter.set_normal_distance_weight(weight)
    segmenter.set_method_type(pcl.SAC_RANSAC)
    segmenter.set_max_iterations(iterations)
    segmenter.set_distance_threshold(threshold)
    return segmenter


def _horizontal_extent(points: np.ndarray, max_gap: float) -> float:
    """Length (m) of the longest gap-free run of a point set along its main horizontal direction.

    A wall gives one long run; a plane that grazes the fronts of two wells
    gives two short ones.
    """
    xy = points[:, :2] - points[:, :2].mean(axis=0)
    if len(xy) < 2:
        return 0.0
    direction = np.linalg.svd(xy, full_matrices=False)[2][0]
    along = np.sort(xy @ direction)
    breaks = np.nonzero(np.diff(along) > max_gap)[0]
    starts = np.concatenate([[0], breaks + 1])
    ends = np.concatenate([breaks, [len(along) - 1]])
    return float(np.max(along[ends] - along[starts]))


def remove_planes(cloud: pcl.PointCloud, params: CylinderParams) -> pcl.PointCloud:
    """Strip the largest planes one by one while they are big and wide.

    Stops when the largest plane left has fewer than min_plane_points points
    or no gap-free stretch (gaps up to three voxels) of min_plane_extent_m: a
    vertical strip of a well fits a plane too, and removing it would cut the
    well apart.
    """
    for _ in range(params.max_planes):
        if cloud.size < params.min_points:
            break
        segmenter = _segmenter(
            cloud,
            pcl.SACMODEL_NORMAL_PLANE,
            params.plane_normal_weight,
            params.plane_max_iterations,
            params.plane_distance_m,
            params.normal_ksearch,
        )
        indices, _ = segmenter.segment()
        if len(indices) < params.min_plane_points:
            break
        if (
            _horizontal_extent(cloud.to_array()[indices], 3.0 * params.voxel_leaf_m)
            < params.min_plane_extent_m
        ):
            break
        cloud = cloud.extract(indices, negative=True)
    return cloud


def crop(points: np.ndarray, rgb: np.ndarray, viewpoint: np.ndarray, params: CylinderParams):
    """Points within max_distance_m of the viewpoint (horizontally) and inside the height band."""
    horizontal = np.hypot(points[:, 0] - viewpoint[0], points[:, 1] - viewpoint[1])
    keep = (
        (horizontal <= params.max_distance_m)
        & (points[:, 2] >= params.min_height_m)
        & (points[:, 2] <= params.max_height_m)
    )
    return points[keep], rgb[keep]


def off_walls(points: np.ndarray, grid: OccupancyGrid, margin: float) -> np.ndarray:
    """Mask of points farther than `margin` from every occupied cell of the static map (outside counts as far)."""
    rows, cols = grid.world_to_cell(points[:, 0], points[:, 1])
    inside = grid.in_bounds(rows, cols)
    keep = np.ones(len(points), dtype=bool)
    keep[inside] = grid.wall_distance[rows[inside], cols[inside]] > margin
    return keep


def detect_cylinders(
    points: np.ndarray,
    rgb: np.ndarray,
    viewpoint: np.ndarray,
    params: CylinderParams,
    grid: OccupancyGrid | None = None,
) -> list[CylinderCandidate]:
    """The cylinders (at most max_cylinders) in a cloud (map frame, N x 3) seen from `viewpoint`.

    With a static map `grid`, points within wall_margin_m of its walls are
    dropped first. After each accepted cylinder its points are removed and
    the next one is sought (the student system fitted one per cloud and
    missed a well standing behind another). Non-finite points are dropped; a
    cloud with more than max_points points left in the crop is thinned evenly
    to max_points, so a huge cloud costs little more than the Kinect's. Raises
    ValueError for a cloud that is malformed or a viewpoint that is not finite.
    """
    points = np.asarray(points, dtype=np.float32)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"points must be N x 3, got shape {points.shape}")
    if len(rgb) != len(points):
        raise ValueError(f"{len(points)} points but {len(rgb)} colours")
    viewpoint = np.asarray(viewpoint, dtype=float)
    if viewpoint.shape != (3,) or not np.all(np.isfinite(viewpoint)):
        raise ValueError(f"viewpoint must be 3 finite numbers, got {viewpoint.tolist()}")
    finite = np.all(np.isfinite(points), axis=1)
    points, rgb = crop(points[finite], np.asarray(rgb)[finite], viewpoint, params)
    if len(points) > params.max_points:
        stride = -(-len(points) // params.max_points)  # ceil: every stride-th point is kept
        points, rgb = points[::stride], rgb[::stride]
    if grid is not None and params.wall_margin_m > 0:
        keep = off_walls(points, grid, params.wall_margin_m)
        points, rgb = points[keep], rgb[keep]
    if len(points) < params.min_points:
        return []
    voxel = _pcl_cloud(points).make_voxel_grid_filter()
    voxel.set_leaf_size(params.voxel_leaf_m, params.voxel_leaf_m, params.voxel_leaf_m)
    cloud = remove_planes(voxel.filter(), params)
    found: list[CylinderCandidate] = []
    while len(found) < params.max_cylinders and cloud.size >= params.min_points:
        segmenter = _segmenter(
            cloud,
            pcl.SACMODEL_CYLINDER,
            params.cylinder_normal_weight,
            params.cylinder_max_iterations,
            params.cylinder_distance_m,
            params.normal_ksearch,
        )
        segmenter.set_radius_limits(params.min_radius_m, params.max_radius_m)
        indices, coefficients = segmenter.segment()
        if len(indices) < params.min_inliers or len(coefficients) != 7:
            break
        if len(indices) < params.min_inlier_fraction * cloud.size:
            break
        remaining = cloud.to_array()
        candidate = _accept(remaining[indices], coefficients, points, rgb, viewpoint, params)
        if candidate is None:
            break
        found.append(candidate)
        near_axis = np.hypot(remaining[:, 0] - candidate.centre[0], remaining[:, 1] - candidate.centre[1])
        rest = remaining[near_axis > candidate.radius_m + params.cylinder_clearance_m]
        if len(rest) < params.min_points:
            break
        cloud = _pcl_cloud(rest)
    return found


def _accept(
    inliers, coefficients, points, rgb, viewpoint, params: CylinderParams
) -> CylinderCandidate | None:
    """Check a RANSAC fit (vertical, tall, convex towards the camera, shaped like one) and measure it."""
    axis_point = np.asarray(coefficients[:3], dtype=float)
    axis = np.asarray(coefficients[3:6], dtype=float)
    radius = float(coefficients[6])
    norm = np.linalg.norm(axis)
    if norm == 0 or not params.min_radius_m <= radius <= params.max_radius_m:
        return None
    axis = axis / norm
    if axis[2] < 0:
        axis = -axis
    if math.degrees(math.acos(min(1.0, axis[2]))) > params.max_axis_tilt_deg:
        return None
    z_low, z_high = float(inliers[:, 2].min()), float(inliers[:, 2].max())
    if z_high - z_low < params.min_height_span_m:
        return None
    z_mid = 0.5 * (z_low + z_high)
    centre = axis_point + axis * (z_mid - axis_point[2]) / axis[2]
    to_camera = float(np.hypot(*(viewpoint[:2] - centre[:2])))
    to_surface = np.hypot(inliers[:, 0] - viewpoint[0], inliers[:, 1] - viewpoint[1]).mean()
    if to_surface >= to_camera:
        return None  # the fit's axis lies in front of the points: a concave corner, not a cylinder
    if shape_of_fit(inliers, centre, radius, viewpoint).rejection(params) is not None:
        return None
    offsets = points - centre
    radial = np.linalg.norm(offsets - np.outer(offsets @ axis, axis), axis=1)
    on_surface = (
        (np.abs(radial - radius) <= params.colour_distance_m)
        & (points[:, 2] >= z_low)
        & (points[:, 2] <= z_high)
    )
    if not on_surface.any():
        return None
    return CylinderCandidate(
        centre=centre,
        radius_m=radius,
        axis=axis,
        inliers=len(inliers),
        height_span_m=z_high - z_low,
        mean_rgb=np.asarray(rgb[on_surface], dtype=float).mean(axis=0),
    )


def approach_point(
    grid,
    centre_xy: tuple[float, float],
    viewer_xy,
    distance: float,
    clearance: float,
    max_push: float,
    obstacle_xy: np.ndarray | None = None,
    min_obstacle_points: int = 5,
    turn_step_deg: float = 30.0,
    max_turn_deg: float = 90.0,
    other_wells: np.ndarray | None = None,
    well_radius: float = 0.12,
) -> tuple[float, float] | None:
    """`distance` metres from the centre towards the viewer, pushed off walls until `clearance` is free.

    `grid` is an erazem_geometry OccupancyGrid. The static map does not hold
    the wells, so `obstacle_xy` (N x 2: the cloud's points in the wells'
    height band) must also keep `clearance` away: at least
    `min_obstacle_points` of them nearer block a point (a few are noise).
    When the point on the line to the viewer cannot be used, the line is
    turned about the centre in steps of `turn_step_deg`, alternately to
    either side, up to `max_turn_deg`. None when nothing works (or the
    viewer stands on the centre). `other_wells` (M x 2 centres of wells seen
    before, perhaps outside this cloud) must keep `clearance` + `well_radius`.
    """
    centre = np.asarray(centre_xy, dtype=float)
    towards = np.asarray(viewer_xy, dtype=float)[:2] - centre
    if float(np.linalg.norm(towards)) < 1e-6:
        return None
    obstacles = np.zeros((0, 2)) if obstacle_xy is None else np.asarray(obstacle_xy, dtype=float)[:, :2]
    wells = np.zeros((0, 2)) if other_wells is None else np.asarray(other_wells, dtype=float).reshape(-1, 2)
    base = math.atan2(towards[1], towards[0])
    steps = int(max_turn_deg // turn_step_deg)
    for turn in [0.0] + [sign * k * turn_step_deg for k in range(1, steps + 1) for sign in (1, -1)]:
        heading = base + math.radians(turn)
        x, y = centre + distance * np.array([math.cos(heading), math.sin(heading)])
        pushed = push_off_walls(grid, float(x), float(y), clearance, max_push)
        if pushed is None:
            continue
        near = np.count_nonzero(
            np.hypot(obstacles[:, 0] - pushed[0], obstacles[:, 1] - pushed[1]) < clearance
        )
        on_a_well = np.any(
            np.hypot(wells[:, 0] - pushed[0], wells[:, 1] - pushed[1]) < clearance + well_radius
        )
        if near < min_obstacle_points and not on_a_well:
            return pushed
    return None


class WellsSeen:
    """Wells this detector found before (map frame): the static map does not hold them, and a
    well outside the current cloud must still keep an approach point off it.

    A centre joins the nearest remembered well within `merge_distance` (running mean) or
    starts a new one; only wells seen `min_sightings` times count (one odd fit is no well).
    """

    def __init__(self, merge_distance: float = 0.3, min_sightings: int = 2):
        self.merge_distance = merge_distance
        self.min_sightings = min_sightings
        self.centres: list[np.ndarray] = []
        self.counts: list[int] = []

    def add(self, xy) -> None:
        xy = np.asarray(xy, dtype=float)[:2]
        if self.centres:
            distances = [float(np.linalg.norm(c - xy)) for c in self.centres]
            i = int(np.argmin(distances))
            if distances[i] <= self.merge_distance:
                self.counts[i] += 1
                self.centres[i] = self.centres[i] + (xy - self.centres[i]) / self.counts[i]
                return
        self.centres.append(xy)
        self.counts.append(1)

    def others(self, xy) -> np.ndarray:
        """Centres (N x 2) of the confirmed wells other than the one at `xy`."""
        xy = np.asarray(xy, dtype=float)[:2]
        keep = [
            c
            for c, n in zip(self.centres, self.counts, strict=True)
            if n >= self.min_sightings and np.linalg.norm(c - xy) > self.merge_distance
        ]
        return np.array(keep).reshape(-1, 2)
