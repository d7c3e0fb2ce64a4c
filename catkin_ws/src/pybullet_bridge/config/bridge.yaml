# Parameters of the pybullet_bridge node (loaded into its private namespace by
# launch/sim.launch). Units: metres, seconds, radians unless a name says deg.

# Seed of every random choice (depth noise, odometry drift, people's wording).
seed: 1
# /clock rate (Hz of sim time), at most one tick per physics step. Every node
# receives every tick (rospy, use_sim_time), and on two cores a tick per 120 Hz
# physics step cost more CPU than the localiser (bench/bench_system.py); 40 Hz
# keeps the nodes' 10 and 20 Hz loops on whole ticks.
clock_rate_hz: 40.0
# Odometry, tf and joint_states rate (Hz of sim time).
state_rate_hz: 30.0
# /sim/ground_truth rate (Hz); the contract asks for at least 20.
ground_truth_rate_hz: 30.0
# Every n-th pixel (in both directions) goes into /camera/depth/points (2 = a quarter).
cloud_stride: 2
# Seconds added to the depth image's stamp to reproduce unsynchronised images
# (0 = same stamp as rgb; ignored with noise off).
depth_stamp_offset: 0.0
# Kinect render worker processes, each rendering a band of the frame's rows while the
# bridge steps the physics and publishes (PyBullet holds Python's GIL while it renders,
# so threads cannot overlap it); 0 = render in the bridge's own process.
render_processes: 2
# Sim seconds from a Kinect frame's capture (its stamp) to its publication (a real
# Kinect's frames arrive about 100 ms late too). With render_processes, the
# frame renders meanwhile in the render workers while the physics steps and the last
# frame is published; one camera period lets a 640 x 480 render (45-70 ms of CPU on a
# loaded 2-core machine) overlap everything else. 0 = publish in the step that captured it.
camera_latency_s: 0.1
# Sensor faults (pybullet_bridge/faults.py; sim.launch args of the same names): the depth sigma
# times this, the chance that a whole Kinect frame (images, camera_info, scan, cloud) is lost, the
# wheel scale errors and slip times this. 1, 0, 1 change nothing; depth noise and drift need noise on.
depth_noise_scale: 1.0
frame_drop_probability: 0.0
odometry_drift_scale: 1.0
# Odometry covariance diagonal (x, y, z, roll, pitch, yaw) reported on /odom.
odom_pose_covariance: [0.001, 0.001, 1000000.0, 1000000.0, 1000000.0, 0.003]
odom_twist_covariance: [0.001, 0.001, 1000000.0, 1000000.0, 1000000.0, 0.003]
# Sim seconds between a question on /greeter/say and the person's answer.
answer_delay_s: 0.5

sim:
  # Fixed physics step (s): everything advances in these steps of sim time.
  physics_step_s: 0.008333333333333333
  drive:
    radius_m: 0.18               # base disc radius (collisions)
    wheel_separation_m: 0.23     # distance between the wheels (odometry)
    max_linear_mps: 0.5          # |v| limit
    max_angular_rps: 2.0         # |w| limit
    max_linear_accel: 1.0        # m/s^2
    max_angular_accel: 4.0       # rad/s^2
    cmd_timeout_s: 0.5           # stop when no /cmd_vel arrived for this long
    contact_tolerance_m: 0.002   # closer than radius + this counts as touching
  odometry_noise:                # used only with noise on
    left_scale_error: 0.003      # left wheel reads 0.3 % long
    right_scale_error: -0.002    # right wheel reads 0.2 % short
    slip_sigma_per_sqrt_m: 0.002 # random slip, metres per sqrt(metre) travelled
  kinect:
    width: 640
    height: 480
    horizontal_fov_deg: 60.0
    rate_hz: 10.0
    min_range_m: 0.45            # nearer depth is NaN (Kinect v1 minimum)
    max_range_m: 8.0             # farther depth is NaN
    clip_near_m: 0.05            # renderer clipping planes (must bracket the range)
    clip_far_m: 12.0
    noise_base_m: 0.0012         # depth sigma = base + quadratic * (z - reference)^2
    noise_quadratic: 0.0019
    noise_reference_m: 0.4
    renderer: tiny               # tiny (TinyRenderer, CPU, ~50 ms at 640x480) or egl (Mesa, ~12 ms, shadow-map artefacts)
    reuse_still_frames: true     # a frame whose scene did not move (camera, arm, rings) reuses the last render, fresh noise
  scan:
    band_rows: 10                # rows around the optical centre used for /scan (median per column)
    range_min_m: 0.45
    range_max_m: 8.0
  lighting:
    ambient_gain: 0.85           # brightness multiplier far from every lamp
    light_direction: [2.0, -3.0, 6.0]  # towards the renderer's directional light (walls facing it are brighter)
    ambient_coefficient: 0.6     # renderer shading: ambient, diffuse and specular parts
    diffuse_coefficient: 0.45
    specular_coefficient: 0.0
    gain_grid_stride: 4          # the brightness field is evaluated every n-th pixel (it varies over metres)
    lamps:                       # ceiling lamps: +gain near (x, y), Gaussian radius
      - {x: 0.0, y: 0.0, gain: 0.25, radius_m: 2.0}
      - {x: 3.0, y: 2.0, gain: 0.20, radius_m: 1.5}
      - {x: -3.0, y: -2.0, gain: 0.25, radius_m: 1.8}
  appearance:
    colours:                     # RGBA of the colour labels on rings and wells
      black: [0.05, 0.05, 0.05, 1.0]
      white: [0.97, 0.97, 0.97, 1.0]
      red: [0.85, 0.08, 0.08, 1.0]
      green: [0.10, 0.70, 0.15, 1.0]
      blue: [0.10, 0.20, 0.85, 1.0]
      yellow: [0.92, 0.85, 0.10, 1.0]
    wall_rgba: [0.95, 0.95, 0.95, 1.0]
    floor_rgba: [0.55, 0.55, 0.55, 1.0]
    floor_half_extent_m: 15.0
    ring_major_radius_m: 0.07
    ring_tube_radius_m: 0.015
    face_texture_px: 256         # texture size of a face picture (edge: erazem_world.faces.FACE_PICTURE_SIZE_M)
    face_wall_offset_m: 0.005    # pictures float this far in front of their pose (no z-fighting)
  arm:
    mount_xyz: [-0.02, 0.0, 0.40]        # arm_base_link in base_link
    shoulder_height_m: 0.05              # arm_link_1 -> shoulder joint
    link_lengths_m: [0.30, 0.25, 0.12]   # upper arm, forearm, wrist-to-tip
    lower_limits_rad: [-3.1, -2.0, -2.6, -2.6]
    upper_limits_rad: [3.1, 2.0, 2.6, 2.6]
    max_joint_speed_rps: 1.5
  hearing:
    hearing_range_m: 1.0         # a person hears the robot this close to the face
    facing_tolerance_deg: 30.0   # ... with the face within this angle of the robot's heading
    mumble_probability: 0.0      # chance that an answer is unintelligible
  events:
    coin_horizontal_tolerance_m: 0.08  # tip this close to a well's axis ...
    coin_max_height_above_top_m: 0.30  # ... and above its top, at most this high
    ring_pick_distance_m: 0.06         # tip this close to a ring's centre picks it
    ring_release_height_m: 0.3         # a held ring is dropped when the tip goes lower than this
    ring_floor_z_m: 0.015              # height of a dropped ring's centre (it lies on the floor)
    delivery_range_m: 1.0              # a held ring is delivered within this of a woman's face ...
    delivery_facing_tolerance_deg: 45.0  # ... facing her ...
    offer_min_reach_m: 0.3             # ... with the tip this much nearer her face than the robot centre ...
    offer_min_height_m: 0.45           # ... and this high (the offer_ring pose: 0.40 m ahead, 0.55 m up)
    collision_debounce_s: 1.0          # one collision event per contact and second
  frames:
    base_link_z_m: 0.01
    camera_xyz: [0.10, 0.0, 0.34]      # camera_link in base_link: optical centre 0.35 m up
