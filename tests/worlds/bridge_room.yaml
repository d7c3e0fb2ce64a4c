# A 4 m x 4 m room for the bridge's integration tests: a face straight ahead of
# the start pose, a woman on the left wall, a ring on the right wall and a well
# 0.35 m ahead of the pose (1.0, -1.55, 0) from which the ring is 0.35 m to the right.
name: bridge_room
robot: {x: 0.0, y: 0.0, yaw: 0.0}
walls:
  - {x: 2.0, y: 0.0, yaw: 1.5708, length: 4.1, thickness: 0.1, height: 0.6}
  - {x: -2.0, y: 0.0, yaw: 1.5708, length: 4.1, thickness: 0.1, height: 0.6}
  - {x: 0.0, y: 2.0, yaw: 0.0, length: 4.1, thickness: 0.1, height: 0.6}
  - {x: 0.0, y: -2.0, yaw: 0.0, length: 4.1, thickness: 0.1, height: 0.6}
people:
  - id: gargamel
    role: gargamel
    face: {generate: {seed: 7}}
    pose: {x: 1.94, y: 0.0, z: 0.35, yaw: 3.14159}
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
  - {colour: green, x: 1.0, y: -1.9, z: 0.78}
cylinders:
  - {colour: green, x: 1.35, y: -1.55, radius: 0.12, height: 0.45}
