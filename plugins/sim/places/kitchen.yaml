# The paper's kitchen (Table 1: 110 sq ft = 10.2 m², 29 objects, 432 train
# and 339 test rig frames): one room of an office building with a counter
# run, a fridge, a small table with two equal chairs and the usual clutter.
place: kitchen
description: Office kitchen, one room, counter run on the north wall.
seed: 21
rooms:
  - name: kitchen
    polygon_m: [[0, 0], [3.4, 0], [3.4, 3.0], [0, 3.0]]
    wall_height_m: 2.6
    wall: {recipe: paint, color: [0.86, 0.85, 0.78]}
    floor: {recipe: tiles, color: [0.62, 0.6, 0.56]}
lights:
  - {position_m: [1.0, 1.5, 2.5], intensity: 1.0}
  - {position_m: [2.4, 1.5, 2.5], intensity: 1.0}
objects:
  # Built-ins along the north wall (y = 3.0), facing -y.
  - {id: fridge, model: fridge, pose: {xy_m: [0.4, 2.64], yaw_deg: -90}}
  - {id: counter, model: counter, pose: {xy_m: [1.51, 2.69], yaw_deg: -90}}
  - {id: sink, model: sink, pose: {xy_m: [2.78, 2.69], yaw_deg: -90}}
  - {id: wall_cabinet, model: cabinet, size_m: [0.35, 1.2, 0.7],
     pose: {xy_m: [1.5, 2.82], yaw_deg: -90, z_m: 1.45}}
  # Walls.
  - {id: door, model: door, pose: {xy_m: [3.38, 1.6], yaw_deg: 180}}
  - {id: window, model: window, pose: {xy_m: [1.8, 0.03], yaw_deg: 90}}
  - {id: picture, model: picture, pose: {xy_m: [0.015, 1.9], yaw_deg: 0}}
  - {id: whiteboard, model: whiteboard, size_m: [0.03, 0.9, 0.6],
     pose: {xy_m: [0.6, 0.015], yaw_deg: 90, z_m: 1.0}}
  - {id: shelf, model: shelf, size_m: [0.3, 0.8, 1.2], pose: {xy_m: [3.24, 0.55], yaw_deg: 180}}
  # Table with two equal chairs.
  - {id: table, model: table, size_m: [0.8, 1.2, 0.74], pose: {xy_m: [0.45, 0.9]}}
  - {id: chair_a, model: chair, pose: {xy_m: [1.15, 0.6], yaw_deg: 180}}
  - {id: chair_b, model: chair, twin_of: chair_a, pose: {xy_m: [1.15, 1.2], yaw_deg: 180}}
  # On the table.
  - {id: mug1, model: mug, pose: {xy_m: [0.3, 0.6], on: table}}
  - {id: mug2, model: mug, texture: {recipe: print, color: [0.2, 0.4, 0.8]},
     pose: {xy_m: [0.55, 1.3], on: table}}
  - {id: bottle1, model: bottle, pose: {xy_m: [0.6, 0.5], on: table}}
  - {id: can1, model: can, pose: {xy_m: [0.25, 1.1], on: table}}
  - {id: cereal, model: box, size_m: [0.08, 0.2, 0.3], pose: {xy_m: [0.3, 0.88], on: table}}
  # On the counter and the sink.
  - {id: microwave, model: box, size_m: [0.35, 0.5, 0.3],
     texture: {recipe: metal, color: [0.3, 0.3, 0.32]}, pose: {xy_m: [1.1, 2.75], yaw_deg: -90, on: counter}}
  - {id: bottle2, model: bottle, pose: {xy_m: [1.6, 2.6], on: counter}}
  - {id: bottle3, model: bottle, size_m: [0.09, 0.09, 0.3], pose: {xy_m: [1.75, 2.65], on: counter}}
  - {id: mug3, model: mug, pose: {xy_m: [2.0, 2.55], on: counter}}
  - {id: kettle, model: box, size_m: [0.2, 0.2, 0.25],
     texture: {recipe: plastic, color: [0.85, 0.2, 0.15]}, pose: {xy_m: [1.95, 2.85], on: counter}}
  - {id: can2, model: can, pose: {xy_m: [3.15, 2.85], on: sink}}
  # Floor.
  - {id: bin, model: bin, pose: {xy_m: [2.6, 0.25]}}
  - {id: backpack, model: backpack, pose: {xy_m: [1.6, 0.2], yaw_deg: 90}}
  - {id: plant, model: plant, pose: {xy_m: [0.3, 1.85]}}
  # On the shelf.
  - {id: book1, model: book, pose: {xy_m: [3.24, 0.4], yaw_deg: 180, on: shelf, level: 0}}
  - {id: book2, model: book, pose: {xy_m: [3.24, 0.6], yaw_deg: 180, on: shelf, level: 1}}
  - {id: tea_box, model: box, size_m: [0.15, 0.25, 0.12], pose: {xy_m: [3.24, 0.55], yaw_deg: 180, on: shelf, level: 2}}
scan:
  move_step_m: 0.3
  angle_step_deg: 50
  clearance_m: 0.25
  test_step_m: 0.0151
  test_waypoint_spacing_m: 0.8
test_changes:
  # The revisit in the evening (docs/places.md, "Harder test phases"):
  # the ceiling lights off, a warm lamp in every corner, less ambient
  # light; objects moved, removed, swapped, new and look-alike, drawn
  # from the seed on top of the listed ones.
  generate: {seed: 1201, moved_fraction: 0.2, removed_fraction: 0.05, new_fraction: 0.07,
             lights_off_fraction: 1, corner_lamps: true, swaps: 1, lookalike_fraction: 0.1}
  ambient: 0.38
  moved:
    - {id: mug1, pose: {xy_m: [1.42, 2.5], on: counter}}
    - {id: chair_b, pose: {xy_m: [1.45, 1.35], yaw_deg: 150}}
    - {id: bottle1, pose: {xy_m: [0.6, 0.75], on: table}}
    # The backpack leaves the wall below the window: a surface unseen in
    # training appears (the paper's Fig. 12 case).
    - {id: backpack, pose: {xy_m: [2.05, 0.2], yaw_deg: 80}}
  removed: [can1]
  new:
    # A new mug where the can was.
    - {id: new_mug, model: mug, texture: {recipe: print, color: [0.9, 0.8, 0.1], seed: 999},
       pose: {xy_m: [0.25, 1.1], on: table}}
    - {id: new_laptop, model: laptop, pose: {xy_m: [0.6, 1.0], yaw_deg: 180, on: table}}
  light_gain: 0.85
  light_tint: [1.0, 0.95, 0.85]
test_variants:
  # The mild revisit: a few objects changed, the same lights.
  mild:
    moved:
      - {id: mug1, pose: {xy_m: [1.42, 2.5], on: counter}}
      - {id: chair_b, pose: {xy_m: [1.45, 1.35], yaw_deg: 150}}
      - {id: bottle1, pose: {xy_m: [0.6, 0.75], on: table}}
      # The backpack leaves the wall below the window: a surface unseen in
      # training appears (the paper's Fig. 12 case).
      - {id: backpack, pose: {xy_m: [2.05, 0.2], yaw_deg: 80}}
    removed: [can1]
    new:
      # A new mug where the can was.
      - {id: new_mug, model: mug, texture: {recipe: print, color: [0.9, 0.8, 0.1], seed: 999},
         pose: {xy_m: [0.25, 1.1], on: table}}
      - {id: new_laptop, model: laptop, pose: {xy_m: [0.6, 1.0], yaw_deg: 180, on: table}}
    light_gain: 0.85
    light_tint: [1.0, 0.95, 0.85]
