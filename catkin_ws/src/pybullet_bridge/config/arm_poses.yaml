# Named arm poses for /arm_controller/command (joint order arm_joint_1..4, radians).
# arm_joint_1 turns the arm about the vertical (positive = to the left), joints 2-4
# pitch shoulder, elbow and wrist (0 = pointing straight up, positive = forward).
# Derived with pybullet_bridge.arm.solve_tip_position for the geometry in
# bridge.yaml (arm_base_link 0.40 m above base_link); tests/unit/test_bridge_arm.py
# checks that each pose still puts the tip where its comment says.
joint_names: [arm_joint_1, arm_joint_2, arm_joint_3, arm_joint_4]
poses:
  # Arm straight up, out of the camera's view.
  home: [0.0, 0.0, 0.0, 0.0]
  # Tip pointing down 0.60 m above the floor, 0.35 m in front of the robot centre:
  # over a wishing well (top 0.45 m) standing 0.30-0.40 m ahead.
  toss_coin: [0.0, 0.413, 1.217, 1.512]
  toss_coin_near: [0.0, 0.242, 1.454, 1.446]   # well 0.30 m ahead
  toss_coin_far: [0.0, 0.604, 0.915, 1.623]    # well 0.40 m ahead
  # Tip horizontal, 0.79 m above the floor, 0.35 m to the robot's right:
  # into a ring (centre 0.75-0.80 m up; 0.795 m on the worlds' cubes) beside
  # the robot's right side. The tip picks a ring within 6 cm of its centre.
  reach_ring_right: [-1.514, -0.059, 1.507, 0.122]
  reach_ring_right_near: [-1.504, -0.224, 1.644, 0.15]   # ring 0.30 m to the right
  reach_ring_right_far: [-1.521, 0.109, 1.335, 0.127]    # ring 0.40 m to the right
  # Ring lifted off its hook and held above the robot's right side.
  hold_ring: [-1.514, -0.3, 1.2, 0.4]
  # Tip pointing down 0.20 m above the floor, 0.35 m to the robot's right: below
  # the simulator's ring_release_height_m, so a held ring drops there.
  drop_ring: [-1.514, 1.229, 1.638, 0.275]
  # Tip horizontal, 0.55 m above the floor, 0.40 m in front of the robot centre: the held
  # ring offered to the woman the robot faces (the simulator's ring_delivered needs it).
  # The way there from hold_ring keeps the tip above 0.5 m, so the ring is not let go.
  offer_ring: [0.0, 0.441, 1.942, -0.812]
