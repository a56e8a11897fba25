# The paper's office (Table 1: 180 sq ft = 16.7 m², 40 objects, 637 train
# and 415 test rig frames): one room with two identical desks under the
# north wall, a small meeting table, two bookshelves and a filing cabinet.
# Twins as in real offices: the desks, the two monitors, the two keyboards
# and all four chairs share model, size and texture.
place: office
description: Two-desk office with a meeting table, one room.
seed: 31
rooms:
  - name: office
    polygon_m: [[0, 0], [4.6, 0], [4.6, 3.65], [0, 3.65]]
    wall_height_m: 2.7
    wall: {recipe: paint, color: [0.9, 0.89, 0.85]}
    floor: {recipe: carpet, color: [0.35, 0.37, 0.42]}
lights:
  - {position_m: [1.2, 1.8, 2.6], intensity: 1.0}
  - {position_m: [3.4, 1.8, 2.6], intensity: 1.0}
objects:
  # On the walls: door (east), window (south), whiteboard (west), picture.
  - {id: door, model: door, pose: {xy_m: [4.58, 0.8], yaw_deg: 180}}
  - {id: window, model: window, pose: {xy_m: [2.3, 0.03], yaw_deg: 90}}
  - {id: whiteboard, model: whiteboard, size_m: [0.03, 1.5, 1.0],
     pose: {xy_m: [0.015, 1.8], z_m: 0.95}}
  - {id: picture, model: picture, pose: {xy_m: [0.8, 0.015], yaw_deg: 90}}
  # Two identical desks facing south, each with a monitor and a keyboard.
  - {id: desk_1, model: desk, pose: {xy_m: [1.0, 3.25], yaw_deg: -90}}
  - {id: desk_2, model: desk, twin_of: desk_1, pose: {xy_m: [2.75, 3.25], yaw_deg: -90}}
  - {id: monitor_1, model: monitor, pose: {xy_m: [1.0, 3.45], yaw_deg: -90, on: desk_1}}
  - {id: monitor_2, model: monitor, twin_of: monitor_1,
     pose: {xy_m: [2.75, 3.45], yaw_deg: -90, on: desk_2}}
  - {id: keyboard_1, model: keyboard, pose: {xy_m: [1.0, 3.1], yaw_deg: -90, on: desk_1}}
  - {id: keyboard_2, model: keyboard, twin_of: keyboard_1,
     pose: {xy_m: [2.75, 3.1], yaw_deg: -90, on: desk_2}}
  - {id: mug_1, model: mug, pose: {xy_m: [1.5, 3.1], on: desk_1}}
  - {id: desk_lamp, model: lamp, size_m: [0.15, 0.15, 0.45],
     pose: {xy_m: [0.4, 3.45], on: desk_1}}
  - {id: laptop_1, model: laptop, pose: {xy_m: [3.2, 3.2], yaw_deg: -90, on: desk_2}}
  - {id: bottle_1, model: bottle, pose: {xy_m: [2.2, 3.45], on: desk_2}}
  - {id: can_1, model: can, pose: {xy_m: [2.2, 3.05], on: desk_2}}
  # Four equal chairs: two at the desks, two at the meeting table.
  - {id: chair_1, model: chair, pose: {xy_m: [1.0, 2.5], yaw_deg: 90}}
  - {id: chair_2, model: chair, twin_of: chair_1, pose: {xy_m: [2.75, 2.5], yaw_deg: 90}}
  - {id: chair_3, model: chair, twin_of: chair_1, pose: {xy_m: [0.45, 1.0], yaw_deg: 0}}
  - {id: chair_4, model: chair, twin_of: chair_1, pose: {xy_m: [1.95, 1.0], yaw_deg: 180}}
  # The meeting table and what lies on it.
  - {id: table, model: table, size_m: [0.8, 0.8, 0.74], pose: {xy_m: [1.2, 1.0]}}
  - {id: laptop_2, model: laptop, pose: {xy_m: [1.35, 1.15], yaw_deg: 180, on: table}}
  - {id: mug_2, model: mug, texture: {recipe: print, color: [0.15, 0.45, 0.75]},
     pose: {xy_m: [1.0, 0.75], on: table}}
  - {id: mug_3, model: mug, texture: {recipe: print, color: [0.8, 0.3, 0.2]},
     pose: {xy_m: [1.45, 0.75], on: table}}
  - {id: notebook, model: book, size_m: [0.21, 0.3, 0.02],
     pose: {xy_m: [0.98, 1.1], yaw_deg: 10, on: table}}
  - {id: bottle_2, model: bottle, pose: {xy_m: [1.2, 0.75], on: table}}
  # Two bookshelves on the east wall, facing west.
  - {id: shelf_1, model: shelf, pose: {xy_m: [4.415, 2.0], yaw_deg: 180}}
  - {id: shelf_2, model: shelf, pose: {xy_m: [4.415, 3.1], yaw_deg: 180}}
  - {id: book_1, model: book, pose: {xy_m: [4.43, 1.7], yaw_deg: 180, on: shelf_1, level: 1}}
  - {id: book_2, model: book, texture: {recipe: print, color: [0.2, 0.3, 0.6]},
     pose: {xy_m: [4.43, 1.75], yaw_deg: 180, on: shelf_1, level: 1}}
  - {id: book_3, model: book, texture: {recipe: print, color: [0.25, 0.5, 0.3]},
     pose: {xy_m: [4.43, 1.8], yaw_deg: 180, on: shelf_1, level: 1}}
  - {id: book_4, model: book, size_m: [0.2, 0.04, 0.28],
     pose: {xy_m: [4.42, 2.2], yaw_deg: 180, on: shelf_1, level: 2}}
  - {id: book_5, model: book, texture: {recipe: print, color: [0.7, 0.6, 0.2]},
     pose: {xy_m: [4.43, 2.3], yaw_deg: 180, on: shelf_1, level: 2}}
  - {id: file_box, model: box, size_m: [0.25, 0.3, 0.3],
     pose: {xy_m: [4.43, 1.8], yaw_deg: 180, on: shelf_1, level: 0}}
  - {id: book_6, model: book, pose: {xy_m: [4.43, 2.9], yaw_deg: 180, on: shelf_2, level: 2}}
  - {id: binder_box, model: box, size_m: [0.25, 0.3, 0.3],
     texture: {recipe: print, color: [0.3, 0.3, 0.7]},
     pose: {xy_m: [4.43, 3.2], yaw_deg: 180, on: shelf_2, level: 1}}
  # Filing cabinet on the south wall with the printer on it; the backpack
  # leans against the cabinet doors in training (the occluder of Fig. 12).
  - {id: cabinet, model: cabinet, size_m: [0.45, 0.8, 0.75], pose: {xy_m: [3.4, 0.245], yaw_deg: 90}}
  - {id: printer, model: box, size_m: [0.4, 0.45, 0.25],
     texture: {recipe: plastic, color: [0.85, 0.85, 0.82]},
     pose: {xy_m: [3.4, 0.25], yaw_deg: 90, on: cabinet}}
  - {id: backpack, model: backpack, pose: {xy_m: [3.4, 0.6], yaw_deg: 90}}
  # Floor.
  - {id: bin, model: bin, pose: {xy_m: [0.25, 2.45]}}
  - {id: plant, model: plant, pose: {xy_m: [0.3, 0.3]}}
scan:
  move_step_m: 0.3
  angle_step_deg: 65
  clearance_m: 0.25
  test_step_m: 0.031
  test_waypoint_spacing_m: 0.8
test_changes:
  # The revisit in the evening (docs/places.md, "Harder test phases"):
  # the ceiling lights off, a warm lamp in every corner, less ambient
  # light; objects moved, removed, swapped, new and look-alike, drawn
  # from the seed on top of the listed ones.
  generate: {seed: 1301, moved_fraction: 0.2, removed_fraction: 0.05, new_fraction: 0.07,
             lights_off_fraction: 1, corner_lamps: true, swaps: 1, lookalike_fraction: 0.1}
  ambient: 0.46
  moved:
    - {id: chair_1, pose: {xy_m: [1.2, 2.45], yaw_deg: 70}}
    - {id: chair_3, pose: {xy_m: [0.45, 1.75], yaw_deg: -30}}
    - {id: mug_1, pose: {xy_m: [0.88, 0.8], on: table}}
    - {id: laptop_2, pose: {xy_m: [1.3, 1.2], yaw_deg: 150, on: table}}
    - {id: book_1, pose: {xy_m: [0.55, 3.1], yaw_deg: -80, on: desk_1}}
    - {id: keyboard_2, pose: {xy_m: [2.6, 3.05], yaw_deg: -75, on: desk_2}}
    # The backpack leaves the cabinet: the cabinet doors it hid in training
    # appear (the paper's Fig. 12 case).
    - {id: backpack, pose: {xy_m: [0.14, 2.85], yaw_deg: 0}}
  removed: [can_1, book_5]
  new:
    # A new mug where the can stood.
    - {id: new_mug, model: mug, texture: {recipe: print, color: [0.95, 0.8, 0.1], seed: 4242},
       pose: {xy_m: [2.2, 3.05], on: desk_2}}
    - {id: new_bottle, model: bottle, texture: {recipe: print, color: [0.1, 0.7, 0.4], seed: 4243},
       pose: {xy_m: [1.55, 1.35], on: table}}
    - {id: new_box, model: box, size_m: [0.35, 0.45, 0.3],
       texture: {recipe: print, color: [0.55, 0.35, 0.2], seed: 4244}, pose: {xy_m: [2.3, 0.32], yaw_deg: 15}}
  light_gain: 0.85
  light_tint: [1.0, 0.95, 0.85]
test_variants:
  # The mild revisit: a few objects changed, the same lights.
  mild:
    moved:
      - {id: chair_1, pose: {xy_m: [1.2, 2.45], yaw_deg: 70}}
      - {id: chair_3, pose: {xy_m: [0.45, 1.75], yaw_deg: -30}}
      - {id: mug_1, pose: {xy_m: [0.88, 0.8], on: table}}
      - {id: laptop_2, pose: {xy_m: [1.3, 1.2], yaw_deg: 150, on: table}}
      - {id: book_1, pose: {xy_m: [0.55, 3.1], yaw_deg: -80, on: desk_1}}
      - {id: keyboard_2, pose: {xy_m: [2.6, 3.05], yaw_deg: -75, on: desk_2}}
      # The backpack leaves the cabinet: the cabinet doors it hid in training
      # appear (the paper's Fig. 12 case).
      - {id: backpack, pose: {xy_m: [0.14, 2.85], yaw_deg: 0}}
    removed: [can_1, book_5]
    new:
      # A new mug where the can stood.
      - {id: new_mug, model: mug, texture: {recipe: print, color: [0.95, 0.8, 0.1], seed: 4242},
         pose: {xy_m: [2.2, 3.05], on: desk_2}}
      - {id: new_bottle, model: bottle, texture: {recipe: print, color: [0.1, 0.7, 0.4], seed: 4243},
         pose: {xy_m: [1.55, 1.35], on: table}}
      - {id: new_box, model: box, size_m: [0.35, 0.45, 0.3],
         texture: {recipe: print, color: [0.55, 0.35, 0.2], seed: 4244}, pose: {xy_m: [2.3, 0.32], yaw_deg: 15}}
    light_gain: 0.85
    light_tint: [1.0, 0.95, 0.85]
reference: {area_m2: 16.7, objects: 40, train_frames: 637, test_frames: 415}
