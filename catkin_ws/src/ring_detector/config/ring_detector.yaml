# ring_detector node parameters (private namespace). Units: metres, seconds, pixels.

# Inputs: synchronised RGB, depth (32FC1 metres) and the depth camera's intrinsics.
rgb_topic: /camera/rgb/image_raw
depth_topic: /camera/depth/image_raw
camera_info_topic: /camera/depth/camera_info
# Latched static map: approach points are placed against its walls.
map_topic: /map
# Raw detections (erazem_msgs/ObjectDetection), one per ring per frame.
output_topic: /ring_detections_raw
# Frame of every published pose.
map_frame: map
# message_filters.ApproximateTimeSynchronizer: frames kept per topic and the
# largest stamp difference (s) accepted as one frame (the Kinect stamps match).
sync_queue_size: 5
sync_slop_s: 0.02
# How long to wait for the camera's tf at the frame's stamp, and how much tf history to keep.
tf_timeout_s: 0.2
tf_cache_s: 30.0
# The approach point lies this far out from the wall surface in front of the ring, facing it.
approach_distance_m: 0.45
# The nearest wall must lie within this distance of the ring (its cube counts as wall).
wall_search_radius_m: 0.6
# Rings are seen over walls too: of the approach points on both sides of the wall, the one
# with the least solid map between it and the ring is kept (its cube, ~0.1 m; behind the
# wall also the wall), and none with more than this (m).
max_blocked_m: 0.35
# ... and none farther than this from the ring (distance out + a cube's depth).
max_ring_distance_m: 0.75
# Base radius: an approach point without this much free room around it is not published.
robot_radius_m: 0.18
# Colour model file; empty = erazem_colour/models/colours.npz (make models-colours).
colour_model: ""
# Colour is read from the RGB image at the ring's depth pixels, so it is only as good as
# RGB and depth are in step. A Kinect's two cameras are not hardware-synchronised (and
# stamps can be off): the detector looks up the camera's pose colour_skew_s before the
# frame, and reads the colour where RGB shows the tube within how far that motion moved
# the ring (detector.registration_slack_px / max_registration_px below).
colour_skew_s: 0.1
# Seconds between repeated warnings about bad input.
warn_throttle_s: 5.0

detector:
  # Depth farther than this is dropped (noise grows with distance squared).
  max_depth_m: 3.0
  # Depth slices (m): in each, the near pixels are binarised and the holes of
  # near regions are ring hollow candidates (a hollow showing a surface behind
  # the ring needs a slice between the ring and that surface). Searched only in the
  # image rows that can show a ring (detector.ring_rows). The worlds' walls (0.6 m) are
  # lower than their rings (0.8 m): a ring hung in front of one shows what lies far
  # beyond through its hollow. Slices every 0.1 m would also find one before a taller
  # wall 12 cm behind it (synthetic frames: 58 of 66 views instead of 15) for 36 % more CPU.
  depth_slices_m: [1.4, 2.0, 2.6, 3.0]
  # Each slice is closed with a disc of this size (px; 1 = off) first: noise near the
  # sensor's minimum range leaves pixel-sized specks of no return, each one a hole.
  speckle_kernel_px: 3
  # Hole contour area limits (pixels) and the least minor/major axis ratio of
  # its ellipse (roundness; a ring seen 65 deg off its axis still passes).
  min_hole_area_px: 60.0
  max_hole_area_px: 40000.0
  min_axis_ratio: 0.35
  # Inner radius of the rings (major 0.07 - tube 0.015) and the accepted relative error.
  hole_radius_m: 0.055
  hole_radius_tolerance: 0.4
  # Ring pixels are sought out to this multiple of the hole ellipse (outer/inner radius is 1.55).
  annulus_outer_scale: 1.9
  # The ring must show nearer pixels in this fraction of the angular sectors around the hole.
  annulus_sectors: 12
  min_sector_coverage: 0.8
  # Ring pixels lie at least this much nearer than the hole's median depth.
  min_depth_gap_m: 0.08
  # White (walls, cubes) = HSV value >= this and saturation <= this (0..255); masked out
  # unless fewer than min_colour_fraction of the ring pixels are left (a white ring).
  white_min_value: 150
  white_max_saturation: 45
  min_colour_fraction: 0.25
  # Depth histogram of the ring pixels: bins, and the half-width (m) kept around the
  # dominant bin (the ring's own depth extent when seen at an angle).
  histogram_bins: 24
  ring_depth_window_m: 0.06
  # The annulus pixels within this of the dominant depth (a ring's whole depth extent: 0.17 m
  # across, seen 65 deg off its axis, and its tube) must cover min_sector_coverage of the sectors
  # too: a nearer wall's top corner across the lower half of a farther ring's hollow makes an
  # annulus of nearer pixels with that ring, but a half one at its own depth (gen_1035: false
  # white rings at a wall's end and on its top).
  ring_depth_extent_m: 0.18
  # Fewest ring pixels behind one detection.
  min_ring_pixels: 25
  # The measured surface is the front of the tube: its centre line lies this much deeper.
  surface_to_centre_m: 0.015
  # Rings float above 0.6 m cubes: their centre height (map z) must lie in this band.
  min_height_m: 0.6
  max_height_m: 1.05
  # Candidates closer than this (m) are one ring (the one with more pixels is kept).
  merge_distance_m: 0.1
  # RGB out of step with depth: the tube's depth mask is slid along the ring's motion across
  # the image over colour_skew_s (either way, and this many px off that line) to where RGB
  # shows the most non-white pixels under it, and the colour is read there
  # (ring_detector.registration) ...
  registration_slack_px: 2
  # ... unless that motion needs more than this (px): then the colour is "unknown", and the
  # robustifier votes with the colours of steadier frames.
  max_registration_px: 40

# --- view gate (erazem_geometry.views): skip frames whose view barely changed since the last one
# processed (standing still, creeping); all zero processes every frame. Driving at 0.3 m/s about every
# other frame passes, turning on the spot every frame, standing still one a second. The shutdown log
# line says how many frames were processed.
view_gate:
  min_translation: 0.05  # m the camera moved since the last processed frame
  min_rotation: 0.05     # rad it turned since then
  max_period: 1.0        # s after which a frame is processed anyway
