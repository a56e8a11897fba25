# A tiny place for the README walk-through and CI: one 2.8 m x 2.4 m room,
# 12 objects, train + test render in well under a minute.
place: demo
description: One small study room with a table, two equal chairs and a shelf.
seed: 11
rooms:
  - name: study
    polygon_m: [[0, 0], [2.8, 0], [2.8, 2.4], [0, 2.4]]
    wall_height_m: 2.5
    floor: {recipe: wood, color: [0.55, 0.4, 0.28]}
lights:
  - {position_m: [1.0, 1.2, 2.4], intensity: 1.0}
  - {position_m: [2.2, 1.0, 2.4], intensity: 0.8}
objects:
  - {id: door, model: door, pose: {xy_m: [1.4, 0.02], yaw_deg: 90}}
  - {id: picture, model: picture, pose: {xy_m: [2.785, 1.7], yaw_deg: 180}}
  - {id: table, model: table, size_m: [0.7, 1.0, 0.74], pose: {xy_m: [0.6, 1.7]}}
  - {id: chair1, model: chair, pose: {xy_m: [1.25, 1.7], yaw_deg: 180}}
  - {id: chair2, model: chair, twin_of: chair1, pose: {xy_m: [0.6, 0.9], yaw_deg: 90}}
  - {id: laptop, model: laptop, pose: {xy_m: [0.6, 1.9], yaw_deg: 0, on: table}}
  - {id: mug, model: mug, pose: {xy_m: [0.8, 1.45], on: table}}
  - {id: shelf, model: shelf, size_m: [0.35, 0.9, 1.6], pose: {xy_m: [2.6, 0.6], yaw_deg: 180}}
  - {id: book1, model: book, pose: {xy_m: [2.6, 0.45], yaw_deg: 180, on: shelf, level: 1}}
  - {id: book2, model: book, pose: {xy_m: [2.6, 0.75], yaw_deg: 180, on: shelf, level: 2}}
  - {id: bin, model: bin, pose: {xy_m: [2.5, 2.1]}}
  - {id: plant, model: plant, pose: {xy_m: [0.35, 0.35]}}
scan:
  move_step_m: 0.3
  angle_step_deg: 90
  clearance_m: 0.3
  test_step_m: 0.06
  test_waypoint_spacing_m: 0.6
test_changes:
  # The revisit in the evening (docs/places.md, "Harder test phases"):
  # the ceiling lights off, a warm lamp in every corner, less ambient
  # light; objects moved, removed, swapped, new and look-alike, drawn
  # from the seed on top of the listed ones.
  generate: {seed: 1101, moved_fraction: 0.2, removed_fraction: 0.05, new_fraction: 0.07,
             lights_off_fraction: 1, corner_lamps: true, swaps: 1, lookalike_fraction: 0.1}
  ambient: 0.27
  moved:
    - {id: mug, pose: {xy_m: [0.45, 1.45], on: table}}
    - {id: chair2, pose: {xy_m: [1.3, 0.8], yaw_deg: 135}}
  removed: [book2]
  new:
    - {id: new_box, model: box, size_m: [0.3, 0.35, 0.3], pose: {xy_m: [1.9, 1.9], yaw_deg: 20}}
    - {id: new_can, model: can, pose: {xy_m: [0.85, 2.0], on: table}}
  light_gain: 0.85
  light_tint: [1.0, 0.95, 0.85]
test_variants:
  # The mild revisit: a few objects changed, the same lights.
  mild:
    moved:
      - {id: mug, pose: {xy_m: [0.45, 1.45], on: table}}
      - {id: chair2, pose: {xy_m: [1.3, 0.8], yaw_deg: 135}}
    removed: [book2]
    new:
      - {id: new_box, model: box, size_m: [0.3, 0.35, 0.3], pose: {xy_m: [1.9, 1.9], yaw_deg: 20}}
      - {id: new_can, model: can, pose: {xy_m: [0.85, 2.0], on: table}}
    light_gain: 0.85
    light_tint: [1.0, 0.95, 0.85]
