depth_png_scale: 1000          # PNG units per metre
cameras:
  - name: cam0                 # also the folder name
    width: 640
    height: 480
    fx: 570.3
    fy: 570.3
    cx: 319.5
    cy: 239.5
    depth_min_m: 0.5
    depth_max_m: 4.5
    base_from_camera:          # x_base = R * x_camera + t
      translation_m: [0.0, 0.0, 1.4]
      quaternion_xyzw: [-0.5, 0.5, -0.5, 0.5]
  - name: cam1
    width: 320
    height: 240
    fx: 285.15
    fy: 285.15
    cx: 159.5
    cy: 119.5
    depth_min_m: 0.3
    depth_max_m: 3.0
    base_from_camera:
      translation_m: [0.1, -0.05, 1.1]
      quaternion_xyzw: [-0.6532815, 0.2705981, -0.2705981, 0.6532815]
