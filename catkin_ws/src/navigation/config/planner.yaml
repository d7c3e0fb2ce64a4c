# planner (move_base-like). Values start from the TurtleBot navigation stack
# (costmap_common_params, dwa_local_planner, move_base) scaled to this robot.

# --- frames and rates ---
global_frame: map            # plans and goals in this frame
base_frame: base_footprint   # the robot pose is map -> base_footprint from tf
controller_frequency: 10.0   # Hz of velocity commands (TurtleBot move_base: 5)
planner_frequency: 1.0       # Hz of replanning while a goal is active (TurtleBot: 1)
tf_timeout: 0.2              # s to wait for a transform
pose_timeout: 2.0            # s (sim) without a robot pose before the goal is aborted
costmap_publish_frequency: 0.5  # Hz of /move_base/global_costmap/costmap (only while subscribed)
scan_beam_step: 4            # use every n-th scan beam for the live obstacle layer

# --- costmap ---
robot_radius: 0.18           # m, the base is a disc (TurtleBot 2: 0.18)
footprint_padding: 0.05      # m added to the radius: covers the localiser's error (p95 up to 5 cm on thin-walled worlds)
inflation_radius: 0.5        # m, cost decays to 0 here (TurtleBot: 0.5)
cost_scaling_factor: 5.0     # 1/m, exponential decay of cost beyond the inscribed radius (TurtleBot: 5)
obstacle_range: 2.5          # m, scan hits farther than this are not marked (TurtleBot: 2.5)
raytrace_range: 3.0          # m, beams that returned a hit clear live obstacles up to this range, and
                             # only up to a cell short of the hit (TurtleBot: 3.0); beams without a
                             # return (NaN: closer than 0.45 m, +inf: beyond range) clear nothing, so a
                             # well stays marked while it is in the Kinect's blind zone beside the robot
clear_beam_width: 0.025      # m, a beam clears only live cells whose centre it passes this close to
                             # (half a cell): one grazing a cell corner beside a well proves nothing
blind_mark_from: 0.1         # m from the camera: a NaN beam (something closer than the Kinect's 0.45 m)
                             # that no map wall explains marks its cells from here (the robot's front
                             # edge) to 0.45 m, so a well first met from close by is not driven into
live_static_margin: 0.1      # m, hits this close to map walls are the wall itself, not marked live
live_padding: 0.05           # m more room kept from live obstacles than from walls: only the arc the camera
                             # saw is marked, placed with the localiser's error (~5 cm); a gap beside a well
                             # needs 2 x 0.21 + 0.05 m to be planned through first (squeeze_past_live)
obstacle_depth: 0.25         # m behind each marked hit, along its beam, also marked: what lies right behind a
                             # hit is unseen, not free (an obstacle is assumed a well's diameter thick), so a
                             # goal beside the far side of a well seen only from the front is moved off it;
                             # beams that later pass through those cells to a hit beyond clear them
live_max_pose_sd: 0.25       # m: while /amcl_pose's position sd is over this, scans change nothing in the
                             # live layer, and when it rises over it the live layer is cleared: marks from a
                             # pose the localiser doubts are phantoms (a kidnap's kept a person's approach
                             # point blocked for the rest of the mission); 0.03 m localised, 0.35 after a re-spread
live_settle_s: 4.0           # s after the sd is back under live_max_pose_sd, the live layer is cleared again
                             # (a re-spread filter collapses within 0.3 s, sometimes a few dm off) ...
live_settle_keep_radius: 1.0 # m ... except near the robot, what it cannot see beside and behind it

# --- global planner ---
cost_weight: 3.0             # path cost per metre = 1 + cost_weight * cost / 252 (navfn-like)
goal_snap_radius: 0.5        # m, a goal in inflated space moves to the nearest reachable cell this near
goal_snap_margin: 0.05       # m beyond the inscribed radius a moved goal keeps (when such a cell is near),
                             # so localisation jitter at the goal does not block the last approach
start_escape_radius: 0.5     # m, a robot in inflated space plans from the nearest free cell this near

# --- local controller (pure pursuit) ---
max_linear: 0.3              # m/s (TurtleBot dwa max_vel_x 0.3... 0.5)
max_angular: 1.2             # rad/s (TurtleBot dwa max_rot_vel ~1.0-5.0)
min_linear: 0.05             # m/s, slowest forward speed while following
min_angular: 0.3             # rad/s, slowest turn on the spot, so small heading errors still close quickly
lookahead: 0.35              # m, pure-pursuit carrot distance
rotate_in_place_angle: 0.7   # rad, heading error above which the robot turns on the spot
angular_gain: 2.0            # rad/s per rad of heading error when turning in place
goal_slowdown_radius: 0.5    # m, speed ramps down inside this distance to the goal
xy_goal_tolerance: 0.08      # m (TurtleBot dwa: 0.1-0.15)
yaw_goal_tolerance: 0.1      # rad (TurtleBot dwa: 0.1-0.3)
latch_release_distance: 0.15 # m the plan's end may move (a goal snapped off a new obstacle) and the reached position still counts (3 cells: more than snap wobble)
collision_horizon: 1.0       # s a command is simulated forward for the collision check
collision_step: 0.1          # s between checked poses
hug_lookahead_fractions: [1.0, 0.5, 0.25]  # of lookahead: a blocked arc is tried again to nearer carrots,
                             # which hug the path in a passage barely wider than the robot (gen_1036: 137 s of
                             # 'blocked' between a wall end and a cube, the arc cutting the bend's inner corner)
# The robot drives only toward what its camera has seen: when the path point view_lookahead ahead was
# in none of its recent views (within view_half_angle of the heading, beyond view_blind_range, from
# the poses of the last view_memory_distance), it looks: it turns on the spot until that point is
# within view_resume_angle, then follows the arc. The camera sees 30 deg each side and nothing nearer
# than 0.45 m, and wells are not on the map: the arc round a bend kept a well beside the next leg
# out of view until it was too near to see (nav_wells gen_8: a touch in 2 of 9 runs, twice in a row
# in CI). What a look saw stays in the live layer.
view_lookahead: 0.7          # m: the blind range, the robot's radius and a margin
view_half_angle: 0.45        # rad (26 deg), within the camera's half view (0.52 rad)
view_resume_angle: 0.2       # rad the look turns to
view_blind_range: 0.45       # m, the Kinect's minimum range: a point nearer was not seen
view_memory_distance: 1.0    # m: views from poses farther back than this are forgotten
view_min_clearance: 0.35     # m: nearer an obstacle the robot does not look (by a wall end in a door the
                             # arc back from the look's heading ran into the wall end's inscribed space)

# --- progress and recovery ---
progress_timeout: 10.0       # s without progress_distance of approach (metres left along the plan) before a recovery
progress_distance: 0.1       # m of approach that counts as progress
blocked_timeout: 3.0         # s blocked by an obstacle before a recovery
squeeze_past_live: true      # no plan keeps live_padding from live obstacles: plan and drive keeping from them
                             # only the walls' room (the inscribed radius, whose footprint_padding covers the
                             # localiser's error), until a wide way opens; a gap the world validator passes
                             # is then one the planner plans through
behaviours: [clear_live, rotate, back_off, clear_live, rotate]  # recovery order
max_attempts: 5              # recoveries per goal before it is aborted
rotate_speed: 0.8            # rad/s of the rotate recovery
rotate_angle: 6.2832         # rad turned by the rotate recovery
back_off_speed: 0.1          # m/s of the back-off (reversing, or forward when the obstacle is behind)
back_off_distance: 0.15      # m driven away from the nearest obstacle (reversing unless it is behind);
                             # a robot closer than the inscribed radius backs off before any other recovery
clear_keep_radius: 1.0       # m, clear_live keeps live obstacles this near the robot: it cannot see them
                             # (blind zone within 0.45 m of the camera, beside, behind) to mark them again
