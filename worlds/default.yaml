# The default apartment (about 6 x 5 m, like the course's arena): four rooms.
#   A: bottom-left, B: top-left, C: the right half, split by a partial wall
#   into C-bottom (Gargamel, the robot start) and C-top (a diagonal wall in its corner).
# Doors are 1.0 m wide. Walls are 0.6 m high and 0.1 m thick. Faces hang 2 cm in
# front of the wall surface (0.07 m from the wall's centre line), centre 0.35 m up,
# yaw = where the face looks (into the room). Rings float 0.11 m above 0.2 m white
# cubes (0.6 m high) standing against a wall: ring centre z = 0.6 + 0.11 + 0.085.
# Story: Gargamel likes long dark hair. Three women match: woman_1 is the one
# nearest to him (he rejects her), woman_2 he likes but she will not marry,
# woman_3 he likes and she says yes (favourite colour green).
name: default
robot: {x: 0.8, y: -0.4, yaw: 1.5708}
walls:
  # outer walls
  - {x: 0.0, y: 2.5, yaw: 0.0, length: 6.1, thickness: 0.1, height: 0.6}
  - {x: 0.0, y: -2.5, yaw: 0.0, length: 6.1, thickness: 0.1, height: 0.6}
  - {x: -3.0, y: 0.0, yaw: 1.5708, length: 5.1, thickness: 0.1, height: 0.6}
  - {x: 3.0, y: 0.0, yaw: 1.5708, length: 5.1, thickness: 0.1, height: 0.6}
  # x = -0.5 between rooms A/B and C, doors at y in [-1.6, -0.6] and [0.8, 1.8]
  - {x: -0.5, y: -2.075, yaw: 1.5708, length: 0.95, thickness: 0.1, height: 0.6}
  - {x: -0.5, y: 0.1, yaw: 1.5708, length: 1.4, thickness: 0.1, height: 0.6}
  - {x: -0.5, y: 2.175, yaw: 1.5708, length: 0.75, thickness: 0.1, height: 0.6}
  # y = 0 between rooms A and B, door at x in [-2.2, -1.2]
  - {x: -2.625, y: 0.0, yaw: 0.0, length: 0.85, thickness: 0.1, height: 0.6}
  - {x: -0.85, y: 0.0, yaw: 0.0, length: 0.7, thickness: 0.1, height: 0.6}
  # partial wall y = 0.3 between C-bottom and C-top
  - {x: 2.325, y: 0.3, yaw: 0.0, length: 1.45, thickness: 0.1, height: 0.6}
  # diagonal wall across the top-right corner, from (2.0, 2.5) to (3.0, 1.5)
  - {x: 2.5, y: 2.0, yaw: -0.7854, length: 1.48, thickness: 0.1, height: 0.6}
  # ring cubes (0.2 m, against a wall)
  - {x: -1.0, y: -2.35, yaw: 0.0, length: 0.2, thickness: 0.2, height: 0.6}
  - {x: -0.95, y: 2.35, yaw: 0.0, length: 0.2, thickness: 0.2, height: 0.6}
  - {x: 2.3, y: -2.35, yaw: 0.0, length: 0.2, thickness: 0.2, height: 0.6}
  - {x: 0.8, y: 2.35, yaw: 0.0, length: 0.2, thickness: 0.2, height: 0.6}
  - {x: 2.3, y: 0.15, yaw: 0.0, length: 0.2, thickness: 0.2, height: 0.6}
  # obstacle cubes (0.3 m)
  - {x: 0.2, y: 1.3, yaw: 0.0, length: 0.3, thickness: 0.3, height: 0.6}
  - {x: -2.4, y: 0.6, yaw: 0.0, length: 0.3, thickness: 0.3, height: 0.6}
people:
  - id: gargamel
    role: gargamel
    face: {generate: {seed: 101}}
    pose: {x: 2.93, y: -1.2, z: 0.35, yaw: 3.1416}
    preferences: {hair_colour: dark, hairstyle: long}
    likes: [woman_2, woman_3]
  - id: woman_1
    role: woman
    face: {generate: {seed: 11, hair_colour: dark, hairstyle: long}}
    pose: {x: 1.0, y: -2.43, z: 0.35, yaw: 1.5708}
    hair_colour: dark
    hairstyle: long
    favourite_colour: blue
    will_marry: true
  - id: woman_2
    role: woman
    face: {generate: {seed: 12, hair_colour: dark, hairstyle: long}}
    pose: {x: 2.4505, y: 1.9505, z: 0.35, yaw: -2.3562}
    hair_colour: dark
    hairstyle: long
    favourite_colour: red
    will_marry: false
  - id: woman_3
    role: woman
    face: {generate: {seed: 13, hair_colour: dark, hairstyle: long}}
    pose: {x: -1.8, y: 2.43, z: 0.35, yaw: -1.5708}
    hair_colour: dark
    hairstyle: long
    favourite_colour: green
    will_marry: true
  - id: woman_4
    role: woman
    face: {generate: {seed: 14, hair_colour: dark, hairstyle: short}}
    pose: {x: -0.43, y: 0.1, z: 0.35, yaw: 0.0}
    hair_colour: dark
    hairstyle: short
    favourite_colour: yellow
    will_marry: true
  - id: woman_5
    role: woman
    face: {generate: {seed: 15, hair_colour: bright, hairstyle: long}}
    pose: {x: -2.93, y: -1.2, z: 0.35, yaw: 0.0}
    hair_colour: bright
    hairstyle: long
    favourite_colour: black
    will_marry: true
  - id: woman_6
    role: woman
    face: {generate: {seed: 16, hair_colour: bright, hairstyle: short}}
    pose: {x: -1.8, y: -2.43, z: 0.35, yaw: 1.5708}
    hair_colour: bright
    hairstyle: short
    favourite_colour: red
    will_marry: false
rings:
  - {colour: yellow, x: -1.0, y: -2.35, z: 0.795}
  - {colour: blue, x: -0.95, y: 2.35, z: 0.795}
  - {colour: red, x: 2.3, y: -2.35, z: 0.795}
  - {colour: green, x: 0.8, y: 2.35, z: 0.795}
  - {colour: black, x: 2.3, y: 0.15, z: 0.795}
cylinders:
  - {colour: yellow, x: -1.6, y: -1.0, radius: 0.12, height: 0.45}
  - {colour: blue, x: -1.4, y: 1.5, radius: 0.12, height: 0.45}
  - {colour: red, x: 0.6, y: -1.2, radius: 0.12, height: 0.45}
  - {colour: green, x: 1.3, y: 1.3, radius: 0.12, height: 0.45}
  - {colour: black, x: 0.3, y: -1.8, radius: 0.12, height: 0.45}
