# The arm's named poses for /arm_controller/command (joint order arm_joint_1..4, radians),
# copied from the simulated arm's facts (pybullet_bridge/config/arm_poses.yaml): movement
# must not import the simulator. arm_joint_1 turns the arm about the vertical (positive =
# to the left), joints 2-4 pitch shoulder, elbow and wrist (0 = straight up).
joint_names: [arm_joint_1, arm_joint_2, arm_joint_3, arm_joint_4]
poses:
  # Arm straight up, out of the camera's view.
  home: [0.0, 0.0, 0.0, 0.0]
  # Tip pointing down 0.60 m above the floor, 0.35 / 0.30 / 0.40 m ahead of the robot centre:
  # over a wishing well (top 0.45 m) standing that far ahead.
  toss_coin: [0.0, 0.413, 1.217, 1.512]
  toss_coin_near: [0.0, 0.242, 1.454, 1.446]
  toss_coin_far: [0.0, 0.604, 0.915, 1.623]
  # Tip horizontal, 0.79 m above the floor, 0.35 / 0.30 / 0.40 m to the robot's right:
  # into a ring hanging beside the robot's right side.
  reach_ring_right: [-1.514, -0.059, 1.507, 0.122]
  reach_ring_right_near: [-1.504, -0.224, 1.644, 0.15]
  reach_ring_right_far: [-1.521, 0.109, 1.335, 0.127]
  # Ring lifted off its hook and held above the robot's right side.
  hold_ring: [-1.514, -0.3, 1.2, 0.4]
  # Tip pointing down 0.20 m above the floor, 0.35 m to the right: a held ring drops there.
  drop_ring: [-1.514, 1.229, 1.638, 0.275]
  # Tip horizontal 0.55 m up, 0.40 m ahead: the held ring offered to the woman it faces.
  offer_ring: [0.0, 0.441, 1.942, -0.812]
# m: how far ahead of the robot centre each toss pose puts the tip (the variant nearest
# the well's measured distance is used).
toss_reach_m: {toss_coin_near: 0.30, toss_coin: 0.35, toss_coin_far: 0.40}
# m: how far to the robot's right each reach pose puts the tip.
ring_reach_m: {reach_ring_right_near: 0.30, reach_ring_right: 0.35, reach_ring_right_far: 0.40}
