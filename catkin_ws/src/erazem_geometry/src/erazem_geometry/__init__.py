"""Pure library: pinhole camera model, frames, occupancy-map geometry (world-to-map, nearest wall, Hough wall line, normals, approach points, push-off-walls)."""
