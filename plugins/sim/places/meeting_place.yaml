# The paper's meeting place (Table 1: 1,530 sq ft = 142 m², 82 objects,
# 24,059 train and 7,001 test rig frames): three connected rooms, sparsely
# furnished, so most of the floor is free and the scan is long.
# lobby (8 m x 6 m) with the reception and a waiting corner; north of it the
# boardroom (8 m x 6.5 m) with a ten-seat table; east of it a huddle room
# (6 m x 7 m). Doors: lobby-boardroom and lobby-huddle room.
place: meeting_place
description: Lobby, boardroom and huddle room, three rooms joined by doors.
seed: 51
rooms:
  - name: lobby
    polygon_m: [[0, 0], [8, 0], [8, 6], [0, 6]]
    wall_height_m: 2.8
    wall: {recipe: paint, color: [0.88, 0.86, 0.8]}
    floor: {recipe: tiles, color: [0.55, 0.53, 0.5]}
  - name: boardroom
    polygon_m: [[0, 6], [8, 6], [8, 12.5], [0, 12.5]]
    wall_height_m: 2.8
    wall: {recipe: paint, color: [0.86, 0.88, 0.9]}
    floor: {recipe: carpet, color: [0.32, 0.34, 0.4]}
  - name: huddle
    polygon_m: [[8, 0], [14, 0], [14, 7], [8, 7]]
    wall_height_m: 2.8
    wall: {recipe: paint, color: [0.9, 0.87, 0.84]}
    floor: {recipe: carpet, color: [0.42, 0.38, 0.34]}
openings:
  - {center_m: [4, 6], width_m: 1.2, height_m: 2.1}   # lobby - boardroom
  - {center_m: [8, 3], width_m: 1.2, height_m: 2.1}   # lobby - huddle room
lights:
  - {position_m: [2, 3, 2.7], intensity: 1.0}
  - {position_m: [6, 3, 2.7], intensity: 1.0}
  - {position_m: [2, 9.3, 2.7], intensity: 1.0}
  - {position_m: [6, 9.3, 2.7], intensity: 1.0}
  - {position_m: [11, 2, 2.7], intensity: 1.0}
  - {position_m: [11, 5, 2.7], intensity: 1.0}
objects:
  # ---- Lobby: entrance, reception and a waiting corner. ----
  - {id: entrance, model: door, pose: {xy_m: [2.0, 0.02], yaw_deg: 90}}
  - {id: lobby_window_1, model: window, pose: {xy_m: [5.0, 0.03], yaw_deg: 90}}
  - {id: lobby_window_2, model: window, pose: {xy_m: [7.0, 0.03], yaw_deg: 90}}
  - {id: reception, model: counter, size_m: [0.6, 1.8, 1.05], pose: {xy_m: [6.0, 1.2], yaw_deg: 90}}
  - {id: reception_monitor, model: monitor, pose: {xy_m: [6.3, 1.15], yaw_deg: 90, on: reception}}
  - {id: reception_keyboard, model: keyboard, pose: {xy_m: [5.6, 1.3], yaw_deg: 90, on: reception}}
  - {id: reception_chair, model: chair, pose: {xy_m: [6.0, 0.55], yaw_deg: 90}}
  - {id: lobby_sofa, model: sofa, pose: {xy_m: [0.5, 3.0], yaw_deg: 0}}
  - {id: lobby_table, model: coffee_table, pose: {xy_m: [1.6, 3.0]}}
  - {id: armchair_1, model: chair, pose: {xy_m: [2.5, 2.5], yaw_deg: 180}}
  - {id: armchair_2, model: chair, twin_of: armchair_1, pose: {xy_m: [2.5, 3.5], yaw_deg: 180}}
  - {id: lobby_magazine, model: book, size_m: [0.2, 0.14, 0.02],
     pose: {xy_m: [1.6, 2.8], yaw_deg: 15, on: lobby_table}}
  - {id: lobby_small_plant, model: plant, size_m: [0.2, 0.2, 0.3],
     pose: {xy_m: [1.6, 3.3], on: lobby_table}}
  - {id: lobby_shelf, model: shelf, pose: {xy_m: [0.185, 5.0], yaw_deg: 0}}
  - {id: lobby_book_1, model: book, pose: {xy_m: [0.2, 4.8], on: lobby_shelf, level: 1}}
  - {id: lobby_book_2, model: book, pose: {xy_m: [0.2, 4.85], on: lobby_shelf, level: 1}}
  - {id: lobby_book_3, model: book, pose: {xy_m: [0.2, 4.9], on: lobby_shelf, level: 1}}
  - {id: lobby_book_4, model: book, pose: {xy_m: [0.2, 5.1], on: lobby_shelf, level: 2}}
  - {id: lobby_book_5, model: book, pose: {xy_m: [0.2, 5.15], on: lobby_shelf, level: 2}}
  - {id: lobby_plant_1, model: plant, pose: {xy_m: [0.3, 0.3]}}
  - {id: lobby_plant_2, model: plant, pose: {xy_m: [7.7, 5.7]}}
  - {id: lobby_bin, model: bin, pose: {xy_m: [7.75, 0.3]}}
  - {id: lobby_picture_1, model: picture, pose: {xy_m: [1.5, 5.985], yaw_deg: -90}}
  - {id: lobby_picture_2, model: picture, pose: {xy_m: [6.5, 5.985], yaw_deg: -90}}
  - {id: lobby_lamp, model: lamp, pose: {xy_m: [0.4, 1.6]}}
  # ---- Boardroom: two equal tables joined, ten equal chairs. ----
  - {id: board_table_1, model: table, size_m: [1.8, 1.1, 0.74], pose: {xy_m: [3.1, 9.3]}}
  - {id: board_table_2, model: table, twin_of: board_table_1, pose: {xy_m: [4.9, 9.3]}}
  - {id: board_chair_1, model: chair, pose: {xy_m: [2.6, 8.45], yaw_deg: 90}}
  - {id: board_chair_2, model: chair, twin_of: board_chair_1, pose: {xy_m: [3.5, 8.45], yaw_deg: 90}}
  - {id: board_chair_3, model: chair, twin_of: board_chair_1, pose: {xy_m: [4.5, 8.45], yaw_deg: 90}}
  - {id: board_chair_4, model: chair, twin_of: board_chair_1, pose: {xy_m: [5.4, 8.45], yaw_deg: 90}}
  - {id: board_chair_5, model: chair, twin_of: board_chair_1, pose: {xy_m: [2.6, 10.15], yaw_deg: -90}}
  - {id: board_chair_6, model: chair, twin_of: board_chair_1, pose: {xy_m: [3.5, 10.15], yaw_deg: -90}}
  - {id: board_chair_7, model: chair, twin_of: board_chair_1, pose: {xy_m: [4.5, 10.15], yaw_deg: -90}}
  - {id: board_chair_8, model: chair, twin_of: board_chair_1, pose: {xy_m: [5.4, 10.15], yaw_deg: -90}}
  - {id: board_chair_9, model: chair, twin_of: board_chair_1, pose: {xy_m: [1.9, 9.3], yaw_deg: 0}}
  - {id: board_chair_10, model: chair, twin_of: board_chair_1, pose: {xy_m: [6.1, 9.3], yaw_deg: 180}}
  - {id: board_laptop_1, model: laptop, pose: {xy_m: [2.8, 9.0], yaw_deg: 90, on: board_table_1}}
  - {id: board_laptop_2, model: laptop, pose: {xy_m: [5.2, 9.6], yaw_deg: -90, on: board_table_2}}
  - {id: board_mug_1, model: mug, pose: {xy_m: [3.5, 9.0], on: board_table_1}}
  - {id: board_mug_2, model: mug, texture: {recipe: print, color: [0.2, 0.5, 0.8]},
     pose: {xy_m: [4.5, 9.65], on: board_table_2}}
  - {id: board_mug_3, model: mug, texture: {recipe: print, color: [0.85, 0.3, 0.25]},
     pose: {xy_m: [5.5, 9.0], on: board_table_2}}
  - {id: board_bottle_1, model: bottle, pose: {xy_m: [3.3, 9.6], on: board_table_1}}
  - {id: board_bottle_2, model: bottle, pose: {xy_m: [4.7, 9.0], on: board_table_2}}
  - {id: board_bottle_3, model: bottle, pose: {xy_m: [2.5, 9.6], on: board_table_1}}
  - {id: board_notebook, model: book, size_m: [0.21, 0.3, 0.02],
     pose: {xy_m: [3.7, 9.55], on: board_table_1}}
  - {id: board_whiteboard, model: whiteboard, pose: {xy_m: [0.015, 9.3], yaw_deg: 0}}
  - {id: tv_cabinet, model: cabinet, size_m: [0.45, 1.2, 0.75], pose: {xy_m: [7.77, 9.3], yaw_deg: 180}}
  - {id: tv, model: monitor, size_m: [0.2, 1.0, 0.6], pose: {xy_m: [7.8, 9.3], yaw_deg: 180, on: tv_cabinet}}
  - {id: board_window_1, model: window, pose: {xy_m: [2.0, 12.47], yaw_deg: -90}}
  - {id: board_window_2, model: window, pose: {xy_m: [6.0, 12.47], yaw_deg: -90}}
  - {id: board_picture_1, model: picture, pose: {xy_m: [7.985, 11.3], yaw_deg: 180}}
  - {id: board_picture_2, model: picture, pose: {xy_m: [0.015, 11.5], yaw_deg: 0}}
  - {id: board_plant_1, model: plant, pose: {xy_m: [0.35, 12.15]}}
  - {id: board_plant_2, model: plant, pose: {xy_m: [7.65, 12.15]}}
  - {id: board_bin, model: bin, pose: {xy_m: [7.7, 6.35]}}
  - {id: sideboard, model: cabinet, size_m: [0.45, 1.6, 0.75], pose: {xy_m: [4.0, 12.27], yaw_deg: -90}}
  - {id: coffee_pot, model: box, size_m: [0.18, 0.18, 0.28],
     texture: {recipe: metal, color: [0.6, 0.6, 0.62]}, pose: {xy_m: [3.5, 12.3], on: sideboard}}
  - {id: side_mug_1, model: mug, pose: {xy_m: [3.8, 12.2], on: sideboard}}
  - {id: side_mug_2, model: mug, texture: {recipe: print, color: [0.3, 0.7, 0.4]},
     pose: {xy_m: [3.95, 12.35], on: sideboard}}
  - {id: side_bottle, model: bottle, pose: {xy_m: [4.5, 12.3], on: sideboard}}
  # Leans against the sideboard doors in training (the occluder).
  - {id: backpack, model: backpack, pose: {xy_m: [4.3, 11.9], yaw_deg: -90}}
  # ---- Huddle room: a square table for four, whiteboard, TV. ----
  - {id: huddle_table, model: table, size_m: [1.2, 1.2, 0.74], pose: {xy_m: [11.0, 3.5]}}
  - {id: huddle_chair_1, model: chair, pose: {xy_m: [11.0, 2.45], yaw_deg: 90}}
  - {id: huddle_chair_2, model: chair, twin_of: huddle_chair_1, pose: {xy_m: [11.0, 4.55], yaw_deg: -90}}
  - {id: huddle_chair_3, model: chair, twin_of: huddle_chair_1, pose: {xy_m: [9.95, 3.5], yaw_deg: 0}}
  - {id: huddle_chair_4, model: chair, twin_of: huddle_chair_1, pose: {xy_m: [12.05, 3.5], yaw_deg: 180}}
  - {id: huddle_laptop, model: laptop, pose: {xy_m: [11.0, 3.3], yaw_deg: 90, on: huddle_table}}
  - {id: huddle_mug, model: mug, pose: {xy_m: [10.7, 3.8], on: huddle_table}}
  - {id: huddle_bottle, model: bottle, pose: {xy_m: [11.3, 3.8], on: huddle_table}}
  - {id: huddle_whiteboard, model: whiteboard, pose: {xy_m: [13.985, 3.5], yaw_deg: 180}}
  - {id: huddle_window_1, model: window, pose: {xy_m: [10.0, 0.03], yaw_deg: 90}}
  - {id: huddle_window_2, model: window, pose: {xy_m: [12.5, 0.03], yaw_deg: 90}}
  - {id: huddle_shelf, model: shelf, pose: {xy_m: [11.0, 6.815], yaw_deg: -90}}
  - {id: huddle_book_1, model: book, pose: {xy_m: [10.8, 6.8], yaw_deg: -90, on: huddle_shelf, level: 1}}
  - {id: huddle_book_2, model: book, pose: {xy_m: [10.85, 6.8], yaw_deg: -90, on: huddle_shelf, level: 1}}
  - {id: huddle_book_3, model: book, pose: {xy_m: [11.1, 6.8], yaw_deg: -90, on: huddle_shelf, level: 2}}
  - {id: huddle_book_4, model: book, pose: {xy_m: [11.15, 6.8], yaw_deg: -90, on: huddle_shelf, level: 2}}
  - {id: huddle_plant, model: plant, pose: {xy_m: [13.65, 6.65]}}
  - {id: huddle_bin, model: bin, pose: {xy_m: [8.3, 6.7]}}
  - {id: huddle_tv_cabinet, model: cabinet, size_m: [0.45, 1.0, 0.75], pose: {xy_m: [8.235, 5.5], yaw_deg: 0}}
  - {id: huddle_tv, model: monitor, size_m: [0.2, 0.9, 0.55],
     pose: {xy_m: [8.25, 5.5], yaw_deg: 0, on: huddle_tv_cabinet}}
  - {id: huddle_picture, model: picture, pose: {xy_m: [13.985, 6.0], yaw_deg: 180}}
  - {id: huddle_box, model: box, pose: {xy_m: [13.6, 0.4]}}
scan:
  move_step_m: 0.3
  angle_step_deg: 28.8
  clearance_m: 0.3
  test_step_m: 0.0246
  test_waypoint_spacing_m: 1.0
test_changes:
  # The revisit in the evening (docs/places.md, "Harder test phases"):
  # the ceiling lights off, a warm lamp in every corner, less ambient
  # light; objects moved, removed, swapped, new and look-alike, drawn
  # from the seed on top of the listed ones.
  generate: {seed: 5101, moved_fraction: 0.2, removed_fraction: 0.05, new_fraction: 0.07,
             lights_off_fraction: 1, corner_lamps: true, swaps: 2, lookalike_fraction: 0.1}
  ambient: 0.54
  moved:
    # The backpack leaves the sideboard: the doors it hid in training
    # appear (the paper's Fig. 12 case).
    - {id: backpack, pose: {xy_m: [1.0, 7.0], yaw_deg: 30}}
  removed: [board_mug_1]
  new:
    # A new bottle where the removed mug stood.
    - {id: new_bottle, model: bottle, texture: {recipe: print, color: [0.1, 0.6, 0.9], seed: 5151},
       pose: {xy_m: [3.5, 9.0], on: board_table_1}}
  light_gain: 0.85
  light_tint: [1.0, 0.95, 0.85]
test_variants:
  # The mild revisit: a few objects changed, the same lights.
  mild:
    generate: {seed: 5101, moved_fraction: 0.2, removed_fraction: 0.05, new_fraction: 0.07}
    moved:
      # The backpack leaves the sideboard: the doors it hid in training
      # appear (the paper's Fig. 12 case).
      - {id: backpack, pose: {xy_m: [1.0, 7.0], yaw_deg: 30}}
    removed: [board_mug_1]
    new:
      # A new bottle where the removed mug stood.
      - {id: new_bottle, model: bottle, texture: {recipe: print, color: [0.1, 0.6, 0.9], seed: 5151},
         pose: {xy_m: [3.5, 9.0], on: board_table_1}}
    light_gain: 0.85
    light_tint: [1.0, 0.95, 0.85]
reference: {area_m2: 142.1, objects: 82, train_frames: 24059, test_frames: 7001}
