# localiser (amcl-like). Names follow amcl where amcl has the parameter; values
# start from the TurtleBot amcl configuration and are tuned for this robot's
# Kinect scan (60 deg, 0.45-8 m) and the simulator's wheel odometry (~1 % drift).

# --- frames and timing ---
global_frame: map            # frame of the map and of the estimate
odom_frame: odom             # frame of wheel odometry (map -> odom is published)
base_frame: base_footprint   # the robot's base frame
transform_tolerance: 0.2     # s the map -> odom stamp is future-dated (amcl: TurtleBot uses 1.0)
tf_timeout: 0.2              # s to wait for odom -> base at the scan stamp
seed: -1                     # random seed of the filter; -1 = from the OS

# --- initial estimate (the launch file passes the world's start pose) ---
initial_pose_x: 0.0          # m
initial_pose_y: 0.0          # m
initial_pose_a: 0.0          # rad
# The start pose is the world's robot pose, known to the centimetre (a robot put on a marked
# spot), not a click in rviz: amcl's 0.5 m / 15 deg default let the filter lock onto a wrong
# mode 0.6 m off with sd 1 cm in one start of ten, poisoning every detection for ~20 s.
# /initialpose messages bring their own covariance (rviz: amcl's defaults).
initial_cov_xx: 0.01         # m^2 (0.1 m sd; amcl default 0.25)
initial_cov_yy: 0.01         # m^2
initial_cov_aa: 0.0076       # rad^2 (5 deg sd; amcl default (pi/12)^2)
# map -> odom is kept on the parameter server as ~last_pose (amcl's save_pose_rate idea, without
# overwriting initial_pose_*): a localiser respawned by roslaunch (same /run_id) starts from it and
# the odometry of its first scan, so the robot's driving while it was down is not lost.
save_pose_period: 1.0        # s between saves

# --- particle filter ---
min_particles: 500           # TurtleBot amcl: 500
max_particles: 3000          # TurtleBot amcl: 2000-5000; 3000 x 60 beams is ~10 ms per update here
initial_particles: 20000     # particles drawn at (re)initialisation: a 0.5 m sd cloud needs them to hold the truth
kld_err: 0.05                # max KL divergence between true and sampled distribution (amcl 0.05)
kld_z: 0.99                  # upper standard-normal quantile probability (we use the quantile, 2.33)
bin_size_xy: 0.5             # m, KLD histogram bin (amcl's 0.5 m)
bin_size_yaw: 0.1745         # rad, KLD histogram bin (amcl's 10 deg)
# Odometry motion model noise (Probabilistic Robotics). TurtleBot amcl uses 0.2 each,
# for real wheel slip; the simulator's odometry is within ~1 %. Replaying a recorded
# 200 s drive on the default world: 0.2 each gave 6.6 cm mean error, 0.02 gave 3.6 cm,
# these 2.7 cm, while a 1 m wrong start still converged within 7 s.
alpha1: 0.01                 # rotation noise from rotation
alpha2: 0.005                # rotation noise from translation
alpha3: 0.005                # translation noise from translation
alpha4: 0.005                # translation noise from rotation
# Augmented MCL (random particles when the likelihood drops). Off, as in the TurtleBot
# config: replaying the recorded drive with 0.001 / 0.1 it once kidnapped a well
# localised filter (1 m mean error); a 1 m wrong start converges without it.
recovery_alpha_slow: 0.0     # slow average rate (amcl suggests 0.001 to turn it on)
recovery_alpha_fast: 0.0     # fast average rate (amcl suggests 0.1 to turn it on)

# Kidnap detection (lost_detector.py), on every scan, standing or driving: beams that reach
# past the mapped wall at the estimate cannot be explained by anything unmapped; beams that end
# short of it can (wells and cubes), but not most of a scan. When either share is exceeded for
# lost_updates scans in a row, the particles are spread around the estimate again, as wide as a
# 1 m wrong start needs.
lost_see_through_distance: 0.3  # m past the mapped wall that contradicts the estimate
lost_see_through_share: 0.3     # share of the scan's beams that must reach past the walls
lost_short_share: 0.7           # share that must end short of them (a well 0.5 m away fills ~40 %)
lost_updates: 5                 # consecutive contradicting scans before re-spreading (0 = off)
lost_min_beams: 10              # scans with fewer usable beams are not judged
lost_near_range: 0.6            # m: beams the map ends nearer than this are not judged (a wall end
                                # 0.25 m away swings across 40 % of the scan with 5 cm of pose error)
lost_max_blind_share: 0.5       # scans with more of their beams blind (NaN: something nearer than the
                                # Kinect's 0.45 m) are not judged: a well 0.36 m ahead blinds 2/3 of the
                                # view and the rest may end on another well (gen_1033's false alarm)
lost_spread_xy: 0.7             # m, sd of the re-spread cloud in x and y
lost_spread_yaw: 0.35           # rad, sd of the re-spread cloud in yaw (20 deg)
lost_spread_growth: 2.0         # each spread while still lost is this many times wider
lost_clean_updates: 10          # clean scans in a row after which the next spread is narrow again
lost_confident_sd: 0.15         # m, only a filter this sure of its position is judged (a wide one is converging)
lost_max_turn_rate: 0.3         # rad/s: scans taken while the base turns faster are not judged (a sensor's
                                # time offset turns them against the map: depth 100 ms late at 0.6 rad/s
                                # gave false alarms on gen_4); 0 = judge at any turn rate

# --- laser likelihood field ---
z_hit: 0.5                   # weight of the Gaussian hit component (TurtleBot: 0.5; amcl default 0.95)
z_rand: 0.5                  # weight of random readings (TurtleBot: 0.5): cylinders are not in the map
sigma_hit: 0.15              # m, sd of the hit Gaussian (amcl 0.2; 0.1 gave the same mean, higher peaks; 0.05
                             # lost kidnaps, and with score_penetration gains nothing in replays, docs/navigation.md)
max_beams: 60                # beams used per scan (TurtleBot amcl: 60)
max_distance: 2.0            # m, cap of the distance field (amcl laser_likelihood_max_dist)
beam_weight: 1.0             # exponent on the product of beam likelihoods (1 = independent beams)
score_penetration: true      # an endpoint nearest a wall surface that faces away from its beam (past a wall's
                             # middle or behind it) is scored by its depth past the surface facing the beam,
                             # not by its distance to the far face: on 5 cm walls that distance put the
                             # estimate 2 cm ahead of the robot (likelihood_field.py, docs/navigation.md)
penetration_range: 0.2       # m: only endpoints this near such a surface are so scored (a hit on an unmapped
                             # well far from every wall keeps its distance; beam skipping handles it)
# Beam skipping (amcl's do_beamskip, off there by default): a beam that fewer than
# beam_skip_threshold of the particles put within beam_skip_distance of a wall hit something
# unmapped (wells are not on the map) and is left out, unless more than
# beam_skip_error_threshold of all beams would be (then the filter, not the world, is wrong).
# Without it, facing a well beside a wall pulled the estimate ~5 cm towards the wall.
# The distance is below the gap a well leaves to a wall (>= 0.3 m here), above the
# converged particle spread (~3 cm sd); amcl's 0.5 m would keep hits on wells near walls.
beam_skip: true
beam_skip_distance: 0.2      # m (amcl 0.5)
beam_skip_threshold: 0.3     # share of particles (amcl 0.3)
beam_skip_error_threshold: 0.9  # share of beams (amcl 0.9)

# --- updates ---
update_min_d: 0.05           # m travelled before a filter update (TurtleBot 0.25; more updates = less lag)
update_min_a: 0.1            # rad turned before a filter update (TurtleBot 0.2)
resample_interval: 1         # updates between resamplings (TurtleBot 1)
cluster_radius: 0.75         # m around the heaviest bin used for the pose estimate (amcl: best cluster)
random_particle_clearance: 0.18  # m of room a randomly injected particle needs (robot radius)
off_map_log_penalty: -50.0   # log-likelihood added to particles in walls or unknown space (the robot cannot be there)
# A sure filter does not weigh scans taken in fast turns: a depth image stamped off its capture
# turns the scan against the map by turn rate x offset (100 ms at 0.6 rad/s: 3.4 deg), and such
# updates left the estimate 4-6 deg off where the robot then stood (mission_faults: yaw error mean
# 2.6 deg with depth 100 ms late, 1.0 without). The particles follow odometry through the turn
# (its rotation is good to ~0.2 %); the first slower scan is weighed, moved enough or not.
measure_max_turn_rate: 0.3   # rad/s; 0 = weigh every scan (amcl)
measure_gate_sd: 0.1         # m: a filter with a wider position sd (converging) weighs every scan
