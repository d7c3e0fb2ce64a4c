# Robustifier for cylinders: groups raw cylinder detections into trusted objects.
# Loaded as private parameters (~name) of one robustifier node by launch/perception.launch.

# object type handled by this node; also the prefix of the stable ids ("cylinder-1", "cylinder-2", ...)
type: cylinder
# raw detections in (erazem_msgs/ObjectDetection from the cylinder detector, poses in map)
input_topic: /cylinder_detections_raw
# true positives out, re-sent with the same id on every update
output_topic: /cylinder_detections
# visualization_msgs/MarkerArray for rviz
marker_topic: /markers/cylinders
# static map (latched) for the approach-point check
map_topic: /map
# the frame every detection must be in (and the outputs are in)
frame_id: map

# --- grouping (docs/perception.md) ---
# m: a detection this close to an object's current estimate belongs to that object
min_distance: 0.5
# inlier detections an object needs before it is sent as a true positive
threshold: 4
# m: detections farther than this from the cluster's geometric median are outliers (counted, not used)
inlier_distance: 0.10
# m: objects whose estimates come this close (on the same side) are merged into the older one
merge_distance: 0.3
# deg: a detection joins / objects merge only if seen from sides within this angle (180: any side)
max_side_angle_deg: 180
# deg: approach directions farther than this from their medoid are left out of the approach point
approach_inlier_angle_deg: 45
# detections remembered per object (the oldest are forgotten)
max_members: 300
# labels that win a colour / face-label vote only when nothing else was voted
ignored_labels: [unknown]
# rad/s: a detection taken while the base turned this fast weighs 1/2 in the position, 1/(1 + (rate /
# scale)^2) at any rate (0: all weigh 1). A depth image stamped 100 ms after its capture (a fault the
# simulator has) places an object 1.5 m away 15 cm off in a 1 rad/s turn, and a turn's frames (ten a
# second) outnumber the standing ones (one a second through the detector's view gate)
turn_rate_scale: 0.3
# the base's turn rate at a detection comes from tf: odom -> base_frame over the 0.2 s before its stamp
odom_frame: odom
base_frame: base_footprint

# --- approach-point check against the static map ---
# m: free room needed around an approach point (from the static map). The planner's inscribed
# radius is 0.23 (robot_radius 0.18 + footprint_padding 0.05 in navigation/config/planner.yaml);
# a goal nearer a wall than that plus goal_snap_margin (0.05) is moved out by the planner, up to
# 0.11 m here (9 of 110 approaches of a sweep's missions); kept at 0.22 so an object in a narrow
# spot still gets a point (raising it is untested over the sweep)
approach_clearance: 0.22
# m: farthest an approach point is pushed off the walls before falling back to a detection's own point
approach_max_shift: 0.5

# s: every true positive is re-sent this often for late subscribers (0: only on updates)
republish_period: 2.0
# objects seen but not yet trusted (fewer than `threshold` detections) are sent here on the same
# timer, with ids <type>-candidate-<n> ("": not published)
candidate_topic: ""
# detections a candidate needs before it is sent
candidate_min_detections: 1

# --- markers ---
# shape of the object marker: sphere or cylinder
marker_shape: cylinder
# m: marker size x, y, z
marker_size: [0.24, 0.24, 0.45]
# RGBA of an object without a colour label (faces)
marker_default_rgba: [1.0, 0.4, 0.7, 1.0]
# draw every raw detection too (inliers in the object's colour, outliers grey)
show_raw: true
# m: diameter of a raw detection's dot
raw_marker_size: 0.04
# m: approach arrow length, shaft width, head width
arrow_size: [0.3, 0.05, 0.08]
# m: height of the label text
text_height: 0.1
