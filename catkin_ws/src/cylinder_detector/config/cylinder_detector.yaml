# cylinder_detector node parameters (private namespace). Units: metres, seconds.

# Input: the Kinect's xyz + rgb cloud (camera_depth_optical_frame).
cloud_topic: /camera/depth/points
# Latched static map: approach points are pushed off its walls.
map_topic: /map
# Raw detections (erazem_msgs/ObjectDetection), at most one per cloud.
output_topic: /cylinder_detections_raw
# Frame of every published pose.
map_frame: map
# How long to wait for the cloud's tf at its stamp, and how much tf history to keep.
tf_timeout_s: 0.2
tf_cache_s: 30.0
# The approach point lies this far from the cylinder's centre on the line to the robot ...
approach_distance_m: 0.6
# ... moved away from walls until a disc of this radius around it is free (robot radius 0.18 + margin) ...
approach_clearance_m: 0.22
# ... by at most this much (m).
max_push_m: 0.5
# ... by at most this much. The map has no wells: the point is also blocked when this many
# cloud points (in the detector's height band) lie within the clearance of it.
approach_min_obstacle_points: 5
# Where the point is blocked the line is turned about the centre in these steps, alternately to either
# side, up to the largest turn (deg); otherwise the detection is not published.
approach_turn_step_deg: 30.0
approach_max_turn_deg: 90.0
# Colour model file; empty = erazem_colour/models/colours.npz (make models-colours).
colour_model: ""
# Seconds between repeated warnings about bad input.
warn_throttle_s: 5.0

detector:
  # Points farther than this (horizontally, from the camera) are dropped.
  max_distance_m: 2.8
  # Points within this distance (m) of an occupied cell of the static map are
  # dropped before RANSAC (walls and cubes; wells stand at least 0.75 m from walls).
  # Larger than the localisation error; 0 = off.
  wall_margin_m: 0.08
  # Height band (map z) kept: above the floor, below the rings over the cubes
  # (wells are 0.45 m tall).
  min_height_m: 0.03
  max_height_m: 0.55
  # A cloud with more points than this left after the crop is thinned evenly to this many
  # (the Kinect gives at most 307200), so a huge cloud costs little more than the Kinect's.
  max_points: 400000
  # Voxel grid leaf (m) for downsampling (pcl VoxelGrid).
  voxel_leaf_m: 0.02
  # Neighbours for the normal estimation of both RANSAC models.
  normal_ksearch: 30
  # Plane removal (SACMODEL_NORMAL_PLANE): normal weight, iterations, inlier
  # distance; at most max_planes planes, stopping when the largest has fewer
  # than min_plane_points points or spans less than min_plane_extent_m
  # horizontally (a vertical strip of a well, 0.18 m wide at 2 cm, fits a plane too).
  plane_normal_weight: 0.1
  plane_max_iterations: 100
  plane_distance_m: 0.02
  max_planes: 6
  min_plane_points: 150
  min_plane_extent_m: 0.3
  # Cylinder fit (SACMODEL_CYLINDER): normal weight, iterations, inlier distance, radius limits.
  cylinder_normal_weight: 0.1
  cylinder_max_iterations: 1500
  cylinder_distance_m: 0.02
  min_radius_m: 0.08
  max_radius_m: 0.17
  # Fewest points left to try a fit, fewest inliers, and the least inlier share
  # of what is left after the planes are gone.
  min_points: 40
  min_inliers: 40
  min_inlier_fraction: 0.3
  # The axis may lean at most this much from vertical (deg).
  max_axis_tilt_deg: 15.0
  # The inliers must span at least this height (m).
  min_height_span_m: 0.15
  # The inliers, seen from above, must look like a cylinder's visible side (bench_objects.py
  # --cubes counts false wells at cubes): an arc of at least min_arc_deg around the axis
  # (true wells 33 deg and more, slivers of cube faces left beside the map margin 15-22 deg
  # on gen_3 with the pose 4 cm / 3 deg off); no straight line fitting them as well as
  # min_curvature_ratio x the circle's residual (a flat face); and, for arcs of
  # two_planes_min_arc_deg or more, no pair of lines fitting them within max_two_planes_ratio x
  # the circle's residual (two faces of a cube meeting at an edge; true wells 0.8 and more).
  min_arc_deg: 28.0
  min_curvature_ratio: 1.0
  two_planes_min_arc_deg: 60.0
  max_two_planes_ratio: 0.5
  # Full-resolution points within this distance of the fitted surface give the mean colour.
  colour_distance_m: 0.02
  # Wells sought per cloud: after each, the points within its radius + clearance (m) of
  # its axis are removed and the next is fitted.
  max_cylinders: 2
  cylinder_clearance_m: 0.05

# --- view gate (erazem_geometry.views): skip frames whose view barely changed since the last one
# processed (standing still, creeping); all zero processes every frame. Driving at 0.3 m/s about every
# other frame passes, turning on the spot every frame, standing still two a second (a 2 s look at a
# well gives four fits). The shutdown log line says how many frames were processed.
view_gate:
  min_translation: 0.05  # m the camera moved since the last processed frame
  min_rotation: 0.05     # rad it turned since then
  max_period: 0.5        # s after which a frame is processed anyway
