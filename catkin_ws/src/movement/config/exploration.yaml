# Smart exploration (movement.exploration.ExplorationConfig; docs/movement.md).
# Goals come from the static map: closing, Harris corners, Delaunay
# circumcentres, hierarchical clustering, push off walls, coverage goals,
# a short tour and a look-at-walls heading per goal.

# --- the robot and where it may stand ---
robot_radius: 0.18           # m, the base's disc: closing kernel radius (TurtleBot 2: 0.18)
goal_margin: 0.12            # m, a goal keeps robot_radius + this from walls and unknown space (0.30 m)
passage_clearance: 0.21      # m, cells the robot's centre can pass (the planner's inscribed radius 0.18 + 0.03)

# --- corners (Harris + non-maximum suppression on the closed, cropped map) ---
crop_border: 0.5             # m of border kept around the free area when cropping the map image
harris_blur_sigma: 1.0       # cells, Gaussian smoothing before Harris
harris_block_size: 3         # cells, Harris neighbourhood
harris_aperture: 3           # Sobel aperture of Harris (odd)
harris_k: 0.04               # Harris detector free parameter
harris_threshold: 0.02       # a corner needs at least this share of the strongest response
nms_window: 0.25             # m, side of the window in which only the strongest response stays a corner

# --- goals from the triangulation ---
min_goal_distance: 0.9       # m, circumcentres closer than this are merged (hierarchical clustering); goals keep it apart
max_push: 0.6                # m, farthest a goal is moved off a wall before it is dropped

# --- coverage goals ---
view_range: 2.5              # m, a goal looks over the floor in line of sight this far (Kinect's useful depth)
coverage_target: 0.99        # share of the reachable floor that some goal must see; goals are added until it is
candidate_spacing: 0.25      # m, lattice of spots tried as added goals
max_extra_goals: 30          # most goals added for coverage

# --- tour ---
two_opt_passes: 20           # most 2-opt passes over the nearest-neighbour tour (and of the search order's local search)
tour_for: finding            # "finding": the order that finds soonest (movement.search_order: the weighted sum of the
                             # times the goals are done, each weighted by the wall fronts and floor it is the one to
                             # look at); "length": the shortest tour. On paper (bench_movement.py --section search)
                             # finding brings the expected time to a face down; the tour gets longer
search_drive_mps: 0.25       # m/s the search order assumes the robot drives at on average (the planner's max_linear 0.3)
search_look_rps: 0.6         # rad/s of a goal's look-around (movement.yaml look_around_angular_rps)
search_stop_s: 2.0           # s a goal's visit costs besides driving and turning (slowing, stopping, settling)
search_floor_weight: 0.5     # what the floor a well may stand on weighs in the order against the walls (1.0):
                             # faces are looked for first, wells after the woman's colour is known
well_detect_min_range: 0.9   # m: bench_detectability finds wells at 0.9-2.5 m in every view, none at 0.6 or 3.0 m
well_detect_max_range: 2.5   # m (docs/perception.md#detectability)

# --- headings (look at walls: faces and rings hang there) ---
camera_fov: 1.0472           # rad, the camera's horizontal field of view (60 deg)
camera_min_range: 0.45       # m, the depth camera sees nothing closer
min_new_wall_cells: 8        # fewer new wall cells than this in view: look on toward the next goal instead
heading_count: 72            # headings tried per goal (every 5 deg)
lookahead: 0.35              # m, the robot looks along its path this far ahead while driving (the planner's pure pursuit)
drive_view_spacing: 0.3      # m between the poses on each leg whose camera view counts as already seen

# --- goals for detection (what the camera can detect on walls, not only see) ---
detect_min_range: 0.6        # m from the robot's centre: the camera sits 0.10 m ahead of it and sees no depth nearer than 0.45 m
detect_max_range: 2.5        # m: bench_detectability finds a face in 0.82-1.00 of frames out to 3.0 m within 35 deg (Haar box 31 px there), but at 50 deg in only 0.27 at 2.5 m and 0.20 at 3 m
detect_max_incidence_deg: 50.0  # deg off a wall's normal: bench_detectability finds a face in 0.67-0.90 of frames at 50 deg out to 2 m, 0.00-0.40 at 65 deg (docs/perception.md#detectability)
wall_goal_min_distance: 0.2  # m, a goal added for detection keeps this from every goal (a goal too near a wall to detect on it is no view of it)
wall_goal_clearance: 0.28    # m of room (cell centres) a goal added for detection needs: the planner's inscribed 0.23 + a cell's half + a margin
facing_distances: [0.65, 0.9, 1.3]  # m out from an undetected stretch of wall along its normal: spots tried besides the lattice
max_wall_goals: 12           # most goals added for detection
wall_goal_min_cells: 5       # an undetected stretch of wall this many cells long (0.25 m: a face's width) gets a goal;
                             # at 8 (0.4 m) gen_1027's Gargamel, 0.35 m of stub no goal detected, was found after 478 s
