# The demo's room (plugins/sim/places/demo.yaml) with a printed box that
# moves between training and test (30 cm, 30 degrees), nothing else
# changed: the test of object recognition's 6D pose and of the moved
# object's old place (tests/recognition/moved_object_test.cc).
place: moved_box
description: The demo's study room with a printed box that moves.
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
  - {id: box, model: box, size_m: [0.3, 0.35, 0.3], texture: {recipe: print, color: [0.8, 0.6, 0.3]},
     pose: {xy_m: [1.9, 1.6], yaw_deg: 0}}
scan:
  move_step_m: 0.3
  angle_step_deg: 90
  clearance_m: 0.3
  test_step_m: 0.06
  test_waypoint_spacing_m: 0.6
test_changes:
  moved:
    - {id: box, pose: {xy_m: [1.75, 1.85], yaw_deg: 30}}
