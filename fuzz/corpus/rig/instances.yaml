instances:
  - id: 1                      # as in the label maps, 1..65535
    category: chair
    movable: true
    status: static
    color_bgr: [40, 200, 90]
  - {id: 2, category: table, movable: false}
  - {id: 65535, category: mug, movable: true, status: moved}
