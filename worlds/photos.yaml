# The photo apartment: the default world's rooms, rings and wells, with six
# photographs of real people (worlds/faces_real/, see its README for where they
# come from) instead of procedural faces. Recognition must hold on real faces.
# Story: Gargamel (person_6) likes long dark hair. woman_2, woman_3 and woman_5
# have it; he accepts woman_2 and woman_5. woman_3 (nearest to the start among
# them) he rejects, woman_2 will not marry, woman_5 says yes (favourite colour
# green: a green ring and a green well). Hair attributes are the gallery's,
# read by eye from the photos.
name: photos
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
    face: {image: faces_real/person_6.jpg}
    pose: {x: 2.93, y: -1.2, z: 0.35, yaw: 3.1416}
    preferences: {hair_colour: dark, hairstyle: long}
    likes: [woman_2, woman_5]
  - id: woman_1
    role: woman
    face: {image: faces_real/person_1.jpg}
    pose: {x: 1.0, y: -2.43, z: 0.35, yaw: 1.5708}
    hair_colour: dark
    hairstyle: short
    favourite_colour: blue
    will_marry: true
  - id: woman_2
    role: woman
    face: {image: faces_real/person_2.jpg}
    pose: {x: 2.4505, y: 1.9505, z: 0.35, yaw: -2.3562}
    hair_colour: dark
    hairstyle: long
    favourite_colour: red
    will_marry: false
  - id: woman_3
    role: woman
    face: {image: faces_real/person_3.jpg}
    pose: {x: -0.43, y: 0.1, z: 0.35, yaw: 0.0}
    hair_colour: dark
    hairstyle: long
    favourite_colour: yellow
    will_marry: true
  - id: woman_4
    role: woman
    face: {image: faces_real/person_4.jpg}
    pose: {x: -2.93, y: -1.2, z: 0.35, yaw: 0.0}
    hair_colour: bright
    hairstyle: long
    favourite_colour: black
    will_marry: true
  - id: woman_5
    role: woman
    face: {image: faces_real/person_5.jpg}
    pose: {x: -1.8, y: 2.43, z: 0.35, yaw: -1.5708}
    hair_colour: dark
    hairstyle: long
    favourite_colour: green
    will_marry: true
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
