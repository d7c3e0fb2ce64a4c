# A 4 m x 4 m room for short whole-mission tests (mission_restarts, mission_world_changes):
# Gargamel on the east wall, the one woman he will like on the north wall, her ring on a
# pedestal against the south wall (mounted like the default world's rings) and her well
# in the north-east quarter, so the south-west quarter is free for a well moved there.
name: mission_room
robot: {x: 0.0, y: 0.0, yaw: 0.0}
walls:
  - {x: 2.0, y: 0.0, yaw: 1.5708, length: 4.1, thickness: 0.1, height: 0.6}
  - {x: -2.0, y: 0.0, yaw: 1.5708, length: 4.1, thickness: 0.1, height: 0.6}
  - {x: 0.0, y: 2.0, yaw: 0.0, length: 4.1, thickness: 0.1, height: 0.6}
  - {x: 0.0, y: -2.0, yaw: 0.0, length: 4.1, thickness: 0.1, height: 0.6}
  # the ring's pedestal
  - {x: 1.0, y: -1.85, yaw: 0.0, length: 0.2, thickness: 0.2, height: 0.6}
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
  - {colour: green, x: 1.0, y: -1.85, z: 0.795}
cylinders:
  - {colour: green, x: 1.1, y: 1.1, radius: 0.12, height: 0.45}
