# The paper's tea area (Table 1: 1,870 sq ft = 174 m², 329 objects, 21,407
# train and 6,779 test rig frames): two connected rooms of an office floor.
# West: a cafe (12 m x 8 m) with a kitchenette and a book wall on the north
# side and twelve tables with four chairs each. East: a lounge (9.75 m x
# 8 m) with three sofa corners, two rows of desks and an archive wall.
#
# The repeated furniture is written as groups (docs/places.md): one cell
# each, repeated on a grid; group ids read GROUP.ID_I_J. Most test-phase
# changes are generated from a seed (test_changes.generate, see
# plugins/sim/place_gen.h); the two the paper singles out are listed by hand.
place: tea_area
description: Cafe and lounge of an office floor, two rooms joined by a wide opening.
seed: 41
rooms:
  - name: cafe
    polygon_m: [[0, 0], [12, 0], [12, 8], [0, 8]]
    wall_height_m: 2.8
    wall: {recipe: paint, color: [0.9, 0.88, 0.82]}
    floor: {recipe: tiles, color: [0.6, 0.58, 0.55]}
  - name: lounge
    polygon_m: [[12, 0], [21.75, 0], [21.75, 8], [12, 8]]
    wall_height_m: 2.8
    wall: {recipe: paint, color: [0.84, 0.87, 0.9]}
    floor: {recipe: carpet, color: [0.4, 0.36, 0.33]}
openings:
  - {center_m: [12, 3.6], width_m: 1.6, height_m: 2.2}
lights:
  - {position_m: [3, 2, 2.7], intensity: 1.0}
  - {position_m: [9, 2, 2.7], intensity: 1.0}
  - {position_m: [3, 6, 2.7], intensity: 1.0}
  - {position_m: [9, 6, 2.7], intensity: 1.0}
  - {position_m: [15, 2, 2.7], intensity: 0.9}
  - {position_m: [19, 2, 2.7], intensity: 0.9}
  - {position_m: [15, 6, 2.7], intensity: 1.0}
  - {position_m: [19, 6, 2.7], intensity: 1.0}
objects:
  # ---- Cafe: kitchenette on the north wall (y = 8), facing south. ----
  - {id: fridge_1, model: fridge, pose: {xy_m: [0.45, 7.64], yaw_deg: -90}}
  - group: counter
    repeat: [3, 1]
    spacing_m: [1.51, 0]
    origin_m: [1.6, 7.69]
    objects:
      - {id: counter, model: counter, pose: {xy_m: [0, 0], yaw_deg: -90}}
      - {id: wall_cabinet, model: cabinet, size_m: [0.35, 1.2, 0.7],
         pose: {xy_m: [0, 0.13], yaw_deg: -90, z_m: 1.45}}
      - {id: coffee_machine, model: box, size_m: [0.3, 0.25, 0.35],
         texture: {recipe: plastic, color: [0.15, 0.15, 0.17]},
         pose: {xy_m: [-0.45, 0.1], yaw_deg: -90, on: counter}}
      - {id: mug_a, model: mug, pose: {xy_m: [-0.1, -0.1], on: counter}}
      - {id: mug_b, model: mug, texture: {recipe: print, color: [0.2, 0.4, 0.8]},
         pose: {xy_m: [0.05, -0.15], on: counter}}
      - {id: mug_c, model: mug, texture: {recipe: print, color: [0.8, 0.25, 0.2]},
         pose: {xy_m: [0.2, -0.05], on: counter}}
      - {id: bottle, model: bottle, pose: {xy_m: [0.45, 0.1], on: counter}}
      - {id: can, model: can, pose: {xy_m: [0.3, 0.15], on: counter}}
  - {id: sink, model: sink, pose: {xy_m: [5.88, 7.69], yaw_deg: -90}}
  - {id: sink_mug, model: mug, pose: {xy_m: [5.5, 7.5], on: sink}}
  - {id: sink_bottle, model: bottle, pose: {xy_m: [6.25, 7.5], on: sink}}
  - {id: fridge_2, model: fridge, pose: {xy_m: [6.75, 7.64], yaw_deg: -90}}
  # ---- Cafe: four bookshelves on the north wall. ----
  - group: books
    repeat: [4, 1]
    spacing_m: [0.95, 0]
    origin_m: [7.7, 7.815]
    objects:
      - {id: shelf, model: shelf, pose: {xy_m: [0, 0], yaw_deg: -90}}
      - {id: box_low, model: box, size_m: [0.25, 0.3, 0.25],
         pose: {xy_m: [-0.15, -0.01], yaw_deg: -90, on: shelf, level: 0}}
      - {id: book_1, model: book, pose: {xy_m: [-0.3, -0.015], yaw_deg: -90, on: shelf, level: 1}}
      - {id: book_2, model: book, pose: {xy_m: [-0.25, -0.015], yaw_deg: -90, on: shelf, level: 1}}
      - {id: book_3, model: book, pose: {xy_m: [-0.2, -0.015], yaw_deg: -90, on: shelf, level: 1}}
      - {id: book_4, model: book, pose: {xy_m: [-0.15, -0.015], yaw_deg: -90, on: shelf, level: 1}}
      - {id: book_5, model: book, pose: {xy_m: [0.1, -0.015], yaw_deg: -90, on: shelf, level: 2}}
      - {id: book_6, model: book, pose: {xy_m: [0.15, -0.015], yaw_deg: -90, on: shelf, level: 2}}
      - {id: book_7, model: book, pose: {xy_m: [0.2, -0.015], yaw_deg: -90, on: shelf, level: 2}}
      - {id: book_8, model: book, pose: {xy_m: [0.25, -0.015], yaw_deg: -90, on: shelf, level: 2}}
      - {id: box_high, model: box, size_m: [0.2, 0.25, 0.2],
         pose: {xy_m: [0.15, -0.01], yaw_deg: -90, on: shelf, level: 3}}
  # ---- Cafe: twelve tables with four chairs and the usual clutter. ----
  - group: cafe
    repeat: [4, 3]
    spacing_m: [2.75, 2.1]
    origin_m: [1.4, 1.1]
    objects:
      - {id: table, model: table, size_m: [0.8, 1.2, 0.74], pose: {xy_m: [0, 0]}}
      - {id: chair_a, model: chair, pose: {xy_m: [-0.7, -0.3], yaw_deg: 0}}
      # The four chairs of a table are twins; other tables' chairs differ.
      - {id: chair_b, model: chair, twin_of: chair_a, pose: {xy_m: [-0.7, 0.3], yaw_deg: 0}}
      - {id: chair_c, model: chair, twin_of: chair_a, pose: {xy_m: [0.7, -0.3], yaw_deg: 180}}
      - {id: chair_d, model: chair, twin_of: chair_a, pose: {xy_m: [0.7, 0.3], yaw_deg: 180}}
      - {id: mug_a, model: mug, pose: {xy_m: [-0.2, -0.35], on: table}}
      - {id: mug_b, model: mug, texture: {recipe: print, color: [0.3, 0.6, 0.35]},
         pose: {xy_m: [0.2, 0.35], on: table}}
      - {id: bottle, model: bottle, pose: {xy_m: [0.0, 0.0], on: table}}
      - {id: can, model: can, pose: {xy_m: [-0.2, 0.3], on: table}}
      - {id: magazine, model: book, size_m: [0.2, 0.14, 0.02],
         pose: {xy_m: [0.2, -0.3], yaw_deg: 20, on: table}}
  # ---- Cafe: walls and floor. ----
  - {id: door, model: door, pose: {xy_m: [0.02, 6.6], yaw_deg: 0}}
  - {id: window_1, model: window, pose: {xy_m: [1.5, 0.03], yaw_deg: 90}}
  - {id: window_2, model: window, pose: {xy_m: [4.2, 0.03], yaw_deg: 90}}
  - {id: window_3, model: window, pose: {xy_m: [6.9, 0.03], yaw_deg: 90}}
  - {id: window_4, model: window, pose: {xy_m: [9.6, 0.03], yaw_deg: 90}}
  - {id: picture_1, model: picture, pose: {xy_m: [0.015, 1.5], yaw_deg: 0}}
  - {id: picture_2, model: picture, pose: {xy_m: [0.015, 4.0], yaw_deg: 0}}
  - {id: plant_1, model: plant, pose: {xy_m: [0.25, 0.25]}}
  - {id: plant_2, model: plant, pose: {xy_m: [11.6, 0.4]}}
  - {id: bin_1, model: bin, pose: {xy_m: [11.6, 7.55]}}
  - {id: bin_2, model: bin, pose: {xy_m: [0.2, 5.5]}}
  # ---- Lounge: three sofa corners along the south wall. ----
  - group: lounge
    repeat: [3, 1]
    spacing_m: [3.1, 0]
    origin_m: [14.0, 1.8]
    objects:
      - {id: sofa_n, model: sofa, pose: {xy_m: [0, 0.9], yaw_deg: -90}}
      - {id: sofa_s, model: sofa, pose: {xy_m: [0, -0.9], yaw_deg: 90}}
      - {id: coffee_table, model: coffee_table, pose: {xy_m: [0, 0], yaw_deg: 90}}
      - {id: mug_a, model: mug, pose: {xy_m: [-0.3, 0.1], on: coffee_table}}
      - {id: mug_b, model: mug, texture: {recipe: print, color: [0.85, 0.7, 0.2]},
         pose: {xy_m: [0.25, -0.1], on: coffee_table}}
      - {id: magazine, model: book, size_m: [0.2, 0.14, 0.02],
         pose: {xy_m: [0.0, 0.05], yaw_deg: 20, on: coffee_table}}
      - {id: small_plant, model: plant, size_m: [0.2, 0.2, 0.3],
         pose: {xy_m: [0.4, 0.12], on: coffee_table}}
      - {id: bottle, model: bottle, pose: {xy_m: [-0.1, -0.17], on: coffee_table}}
      - {id: lamp, model: lamp, pose: {xy_m: [1.3, 0.9]}}
  # ---- Lounge: two rows of five desks facing north. ----
  - group: desks
    repeat: [5, 2]
    spacing_m: [1.6, 2.2]
    origin_m: [13.8, 5.0]
    objects:
      - {id: desk, model: desk, pose: {xy_m: [0, 0], yaw_deg: -90}}
      - {id: monitor, model: monitor, pose: {xy_m: [0, 0.2], yaw_deg: -90, on: desk}}
      - {id: keyboard, model: keyboard, pose: {xy_m: [0, -0.12], yaw_deg: -90, on: desk}}
      - {id: mug, model: mug, pose: {xy_m: [0.5, -0.1], on: desk}}
      - {id: book, model: book, pose: {xy_m: [-0.5, 0.15], yaw_deg: -90, on: desk}}
      - {id: chair, model: chair, pose: {xy_m: [0, -0.75], yaw_deg: 90}}
  # ---- Lounge: archive shelves on the east wall, facing west. ----
  - group: archive
    repeat: [1, 3]
    spacing_m: [0, 0.95]
    origin_m: [21.565, 4.6]
    objects:
      - {id: shelf, model: shelf, pose: {xy_m: [0, 0], yaw_deg: 180}}
      - {id: box, model: box, size_m: [0.25, 0.3, 0.25],
         pose: {xy_m: [0.01, 0], yaw_deg: 180, on: shelf, level: 0}}
      - {id: book_1, model: book, pose: {xy_m: [0.015, -0.2], yaw_deg: 180, on: shelf, level: 1}}
      - {id: book_2, model: book, pose: {xy_m: [0.015, -0.15], yaw_deg: 180, on: shelf, level: 1}}
      - {id: book_3, model: book, pose: {xy_m: [0.015, -0.1], yaw_deg: 180, on: shelf, level: 1}}
      - {id: book_4, model: book, pose: {xy_m: [0.015, 0.1], yaw_deg: 180, on: shelf, level: 2}}
      - {id: book_5, model: book, pose: {xy_m: [0.015, 0.15], yaw_deg: 180, on: shelf, level: 2}}
  # ---- Lounge: walls and floor. ----
  - {id: window_5, model: window, pose: {xy_m: [14.0, 0.03], yaw_deg: 90}}
  - {id: window_6, model: window, pose: {xy_m: [17.1, 0.03], yaw_deg: 90}}
  - {id: window_7, model: window, pose: {xy_m: [20.2, 0.03], yaw_deg: 90}}
  - {id: picture_3, model: picture, pose: {xy_m: [21.735, 2.0], yaw_deg: 180}}
  - {id: picture_4, model: picture, pose: {xy_m: [12.015, 6.0], yaw_deg: 0}}
  - {id: plant_3, model: plant, pose: {xy_m: [21.45, 3.6]}}
  - {id: plant_4, model: plant, pose: {xy_m: [12.35, 7.6]}}
  - {id: bin_3, model: bin, pose: {xy_m: [15.6, 0.3]}}
  - {id: bin_4, model: bin, pose: {xy_m: [21.2, 7.65]}}
  # Leans against the middle archive shelf in training (the occluder).
  - {id: backpack, model: backpack, pose: {xy_m: [21.28, 5.55], yaw_deg: 180}}
scan:
  move_step_m: 0.3
  angle_step_deg: 20.5
  clearance_m: 0.25
  test_step_m: 0.0215
  test_waypoint_spacing_m: 1.0
test_changes:
  # The revisit in the evening (docs/places.md, "Harder test phases"):
  # the ceiling lights off, a warm lamp in every corner, less ambient
  # light; objects moved, removed, swapped, new and look-alike, drawn
  # from the seed on top of the listed ones.
  generate: {seed: 4101, moved_fraction: 0.2, removed_fraction: 0.05, new_fraction: 0.07,
             lights_off_fraction: 1, corner_lamps: true, swaps: 8, lookalike_fraction: 0.1}
  ambient: 0.46
  moved:
    # The backpack leaves the archive: the shelf's lower boards it hid in
    # training appear (the paper's Fig. 12 case).
    - {id: backpack, pose: {xy_m: [12.45, 6.9], yaw_deg: 0}}
  removed: [cafe.can_1_1]
  new:
    # A new mug where the removed can stood.
    - {id: new_mug, model: mug, texture: {recipe: print, color: [0.95, 0.8, 0.1], seed: 4242},
       pose: {xy_m: [3.95, 3.5], on: cafe.table_1_1}}
  light_gain: 0.85
  light_tint: [1.0, 0.95, 0.85]
test_variants:
  # The mild revisit: a few objects changed, the same lights.
  mild:
    generate: {seed: 4101, moved_fraction: 0.2, removed_fraction: 0.05, new_fraction: 0.07}
    moved:
      # The backpack leaves the archive: the shelf's lower boards it hid in
      # training appear (the paper's Fig. 12 case).
      - {id: backpack, pose: {xy_m: [12.45, 6.9], yaw_deg: 0}}
    removed: [cafe.can_1_1]
    new:
      # A new mug where the removed can stood.
      - {id: new_mug, model: mug, texture: {recipe: print, color: [0.95, 0.8, 0.1], seed: 4242},
         pose: {xy_m: [3.95, 3.5], on: cafe.table_1_1}}
    light_gain: 0.85
    light_tint: [1.0, 0.95, 0.85]
reference: {area_m2: 173.7, objects: 329, train_frames: 21407, test_frames: 6779}
