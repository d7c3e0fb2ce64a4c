# Movement controller (nodes/movement_controller.py). Times are sim seconds, distances metres,
# angles radians. launch/movement.launch loads this file into the node's ~ namespace.

# ---- node wiring ----
# frames of the localiser's pose: tf map -> odom (localiser) -> base_footprint (odometry),
# each looked up at its latest stamp so that the pose stays fresh when the localiser lags
global_frame: map
odom_frame: odom
base_frame: base_footprint
# s: how long a /move_base goal may wait for the planner's action server to appear
move_base_wait_s: 30.0
# rad: an arm joint counts as arrived within this of its commanded position (/joint_states)
arm_joint_tolerance_rad: 0.05
# s: time_from_start of the single trajectory point sent to /arm_controller/command
arm_motion_s: 2.0
# Hz: how often the queue state is republished even without a change (latched anyway)
queue_publish_rate_hz: 1.0
# s: wait this long for the localiser's pose before the exploration tour is planned from
# the map's centre instead
start_pose_wait_s: 20.0
# Exploration goals for the wander task. Empty: computed from /map with
# movement.exploration (config/exploration.yaml). A list of [x, y, yaw] overrides them.
# The tour and the goals done are kept on the parameter server as ~wander_plan (not set here):
# a controller respawned by roslaunch (same /run_id) goes on with the goals it had left.
wander_goals: []

# ---- tasks (movement.tasks.TaskConfig) ----
# Hz: control loop rate of the fine approach and the localisation turn
control_rate_hz: 20.0
# s: wait for the localiser's pose before a task that needs it fails
pose_timeout_s: 5.0
# rad/s: turning speed of the localisation turn (one full turn, measured on /odom)
localise_angular_rps: 0.8
# s: the localisation turn fails when it has not turned 360 deg in this time
localise_timeout_s: 30.0
# s: the turn first waits this long for the localiser's first estimate (the filter anchors its
# initial pose to the odometry of its first scan: turning before it leaves the filter wrong)
localiser_wait_s: 30.0
# retries of a failed /move_base approach before the task is moved to the queue's end
approach_retries: 3
# s: one /move_base attempt of an approach fails after this long
approach_timeout_s: 60.0
# s: one exploration goal of a wander is skipped after this long
wander_goal_timeout_s: 90.0
# s: a wander with no exploration goals yet waits this long for a map to plan them on, and for
# as long as a tour is being planned (on a loaded machine planning took 30 s wall: the first
# two wanders failed for want of goals a second before they came, and the mission with them)
exploration_wait_s: 60.0
# each wander tours the goals left in this pass from where the robot stands (by path, 2-opt),
# rather than going on with the first tour from its first goal left; false: the first tour's order
wander_from_here: true
# from this wander pass on (0 = the first pass, -1 = never) the robot turns a full circle at each
# exploration goal: a search that one tour did not end missed something; before that pass it turns
# only through the goal's planned look-around (the walls it detects best: exploration.look_arcs)
look_around_from_pass: 1
# rad/s: turning speed of the look-around (slower than the localisation turn, for the detectors)
look_around_angular_rps: 0.6
# s: an arm pose must be reached (joint_states) within this
arm_timeout_s: 10.0
# s: the toss / reach pose is held this long before the next pose
arm_hold_s: 1.0
# m: toss_coin fails (approach again) when the best toss pose would miss the well's centre by more
coin_tolerance_m: 0.07
# m: pick_ring fails when the best reach pose would miss the ring's centre by more
ring_tolerance_m: 0.05
# s: after pick_ring the hook's contact switch (/arm/hook_loaded) must read loaded within this, or
# the pick failed (the ring was missed: the arm goes home); after drop_ring it must read empty.
# 0: the arm has no switch (a pick or drop whose poses were reached counts as done)
hook_check_s: 1.0
# s: after a fine approach the pose is read again this long after stopping (the localiser
# updates after the final turn and may move its estimate)
fine_settle_s: 0.5
# passes of a fine approach: another one runs when the settled pose is off the goal by more
# than twice the tolerances
fine_passes: 2
# m: before and during an approach or exploration drive, a localiser this unsure of the position
# (sd from /amcl_pose; ~0.03 m when localised, ~0.4 m just after it re-spread for a kidnap) stops the
# drive and the robot turns on the spot, one full turn (0 = off): sure again halfway, facing one
# flat wall, the filter may have settled beside the true place
relocalise_sd_m: 0.25
# rad/s: turning speed of that turn
relocalise_angular_rps: 0.6
# such turns per goal at most; then the robot drives on whatever the estimate
relocalise_max: 2

# ---- fine approach (movement.fine_approach.FineApproachConfig) ----
# m / rad: the goal is reached within these by the localiser's estimate (the contract asks 5 cm /
# 5 deg against the truth, which adds the localiser's 1-3 cm: at 2 cm a generated world ended 5.0 cm off)
position_tolerance_m: 0.01
yaw_tolerance_rad: 0.035
# m/s: forward speed limits while driving (slow: it drives close to walls and wells)
max_linear_mps: 0.15
min_linear_mps: 0.03
# rad/s: turning speed limits
max_angular_rps: 0.8
min_angular_rps: 0.12
# 1/s: proportional gains (speed per metre, turn rate per radian of heading error)
linear_gain: 1.0
angular_gain: 2.0
# rad: heading error above which the robot stops and turns on the spot
drive_heading_tolerance_rad: 0.35
# m: a goal this close and behind the robot is reached by driving backwards (no swing round):
# the step back from a toss point to its approach point (0.25-0.4 m) reverses along the line it
# came in on instead of turning round twice (12 s -> about 4 s in a gen_1021 mission)
reverse_distance_m: 0.5
# s: the whole fine approach fails after this long
timeout_s: 40.0
# s, m, rad: fails when the phase's error has not shrunk by min_progress in the window
no_progress_window_s: 3.0
min_progress_m: 0.01
min_progress_rad: 0.035
# m: robot disc and well radius for the straight-line check (wells are not on the static map)
robot_radius_m: 0.18
well_radius_m: 0.12
# m: extra room demanded from static-map walls along the line (half a map cell: the map's
# cell-centre distances can overstate a gap); wells are checked exactly (disc against disc)
map_margin_m: 0.025
# ---- what the camera already looked at (movement.view_memory) ----
# in the passes with planned look-arounds (before look_around_from_pass), a wall front counts as
# looked at once it was in the camera's detection envelope (exploration.yaml's detect_* and the
# 60 deg field of view) for seen_dwell_s in all, on the way anywhere or standing; floor likewise in
# the wells' envelope. A goal with fewer than seen_min_front_cells of its own fronts and less than
# seen_min_floor_share of its own floor left is not driven to, a look-around turns only as far as
# its fronts left need, and each tour from here weighs goals by what they have left. false: off
skip_seen: true
# s: time in the detection envelope after which a front or floor cell counts as looked at (the
# robustifier trusts after 4 detections: at the 10 Hz Kinect and the face bench's 0.7-1.0 detection rates
# within 50 deg, 0.4-0.6 s if the detectors keep up; twice that for a loaded machine)
seen_dwell_s: 1.2
# s (sim): the camera's view is sampled this often
seen_sample_s: 0.25
# s: a longer gap between two samples counts as this much (a pause in sampling is not time looking)
seen_max_gap_s: 0.5
# wall-front cells (5 cm each; a face is 5 wide) a goal must have left to be driven to ...
seen_min_front_cells: 5
# ... unless this share of its own floor (where a well may stand) is still left
seen_min_floor_share: 0.2
