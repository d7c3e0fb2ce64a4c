# A 4 m x 4 m room for the arm in a corner (arm_corner.test): the green ring hangs 12 cm in
# front of the south wall, 0.40 m from the east wall and 0.20 m from a 0.3 m block flush
# against the south wall beside it; the robot starts 1.5 m away with a view of it. The brain
# starts at FINDING_RING (tests/worlds/corner_room_start.json): it must trust the ring, find
# a stand between the block and the east wall and pick it up, without touching either.
name: corner_room
robot: {x: 0.6, y: -0.5, yaw: -0.9}
walls:
  - {x: 2.0, y: 0.0, yaw: 1.5708, length: 4.1, thickness: 0.1, height: 0.6}
  - {x: -2.0, y: 0.0, yaw: 1.5708, length: 4.1, thickness: 0.1, height: 0.6}
  - {x: 0.0, y: 2.0, yaw: 0.0, length: 4.1, thickness: 0.1, height: 0.6}
  - {x: 0.0, y: -2.0, yaw: 0.0, length: 4.1, thickness: 0.1, height: 0.6}
  # the block beside the ring, flush against the south wall
  - {x: 1.2, y: -1.8, yaw: 0.0, length: 0.3, thickness: 0.3, height: 0.6}
people:
  - id: gargamel
    role: gargamel
    face: {generate: {seed: 7}}
    pose: {x: -1.94, y: 0.0, z: 0.35, yaw: 0.0}
    preferences: {hair_colour: bright, hairstyle: short}
    likes: [woman_a]
  - id: woman_a
    role: woman
    face: {generate: {seed: 11, hair_colour: bright, hairstyle: short}}
    pose: {x: -1.0, y: 1.94, z: 0.35, yaw: -1.5708}
    hair_colour: bright
    hairstyle: short
    favourite_colour: green
    will_marry: true
rings:
  - {colour: green, x: 1.55, y: -1.83, z: 0.795}
cylinders:
  - {colour: green, x: -1.0, y: 1.0, radius: 0.12, height: 0.45}
