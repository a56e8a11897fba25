# Hand-held RGB-D SfM (one camera, free 6-DoF poses): 7-Scenes / 3DMatch /
# SUN3D frame folders.
#
#   rir run graphs/sfm_handheld.yaml --set input=DATASET --set output=DIR
#
# Leaves DIR/trajectory.txt (TUM, world_from_base = world_from_camera, one
# line per placed tick; flagged ticks are listed in report.json), DIR/rig.yaml,
# DIR/cloud.ply (sparse map) and DIR/report.json.
graph: sfm_handheld
description: Hand-held RGB-D SfM (6 DoF, one camera) on a frame folder.
plugins: [sources, sfm]
args:
  input: {default: ../../shared/data/real/7scenes-redkitchen-a, doc: "frame folder (7-Scenes / 3DMatch / SUN3D)"}
  output: {default: ../out/sfm_handheld, doc: "result folder"}
nodes:
  - name: frames
    type: sources/FrameFolder
    outputs: {FRAMES: rig_frames, RIG: rig}
    params: {path: "${input}"}
  - name: keypoints
    type: sfm/Keypoints
    inputs: {FRAMES: rig_frames, RIG: rig}
    outputs: {KEYPOINTS: keypoints}
  - name: sfm
    type: sfm/PanoramicSfm
    inputs: {KEYPOINTS: keypoints, RIG: rig}
    outputs: {TRAJECTORY: world_from_base, CALIBRATED_RIG: calibrated_rig, REPORT: sfm_report, CLOUD: sparse_map}
    params: {planar: false}
  - name: write
    type: sfm/WriteSfm
    inputs: {TRAJECTORY: world_from_base, RIG: calibrated_rig, REPORT: sfm_report, CLOUD: sparse_map}
    params: {dir: "${output}"}
