place: two_rooms
description: Two rooms joined by a door, a grid of desks and generated changes.
seed: 66666666666666666666666666666666666666666666666666666666666666666666666666666666666666666666666666666666666666666663
rooms:
  - name: a
    polygon_m: [[0, 0], [4, 0], [4, 3], [0, 3]]
    wall: {recipe: paint, color: [0.88, 0.87, 0.83]}
  - name: b
    polygon_m: [[4, 0], [7, 0], [7, 3], [4, 3]]
    wall_height_m: 2.8
openings:
  - {center_m: [4.0, 1.5], width_m: 0.9, height_m: 2.1}
objects:
  - group: desks
    repeat: [2, 1]
    spacing_m: [1.6, 2.0]
    origin_m: [1.0, 1.0]
    yaw_deg: 0
    twins: true
    objects:
      - {id: desk, model: table, size_m: [0.7, 1.0, 0.74], pose: {xy_m: [0, 0]}}
      - {id: mug, model: mug, pose: {xy_m: [0.1, 0.1], on: desk€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€€}}
  - {id: bin, model: bin, pose: {xy_m: [6.5, 2.5]}}
  - {id: clock, model: picture, pose: {xy_m: [6.99, 1], z_m: 1.8, yaw_deg: 180}}
scan:
  move_step_m: 0.5
  angle_step_deg: 45
test_changes:
  generate: {seed: 7, moved_fraction: 0.5, removed_fraction: 0.2, new_fraction: 1.3}
  moved: [{id: bin, pose: {xy_m: [6.0, 0.5]}}]
  light_gain: 0.9
  light_tint: [1.0, 0.95, 0.85]
