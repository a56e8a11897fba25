# Panoramic SfM of a rig sequence (paper §4.3): planar base (x, y, yaw at a
# fixed height, a hard constraint), rig extrinsics adjusted from the nominal
# rig.yaml, segments of 1,000 frames.
#
#   rir run graphs/train_sfm.yaml --set input=SEQ --set output=DIR
#
# Leaves DIR/trajectory.txt, DIR/rig.yaml (calibrated), DIR/cloud.ply and
# DIR/report.json.
graph: train_sfm
description: Panoramic RGB-D SfM of a rig sequence (planar base, rig calibration).
plugins: [sources, sfm]
args:
  input: {default: ../out/sim_kitchen/train, doc: "rig sequence folder"}
  output: {default: ../out/train_sfm, doc: "result folder"}
  segment_frames: {default: 1000, doc: "frames per SfM segment"}
nodes:
  - name: frames
    type: sources/RigSequence
    outputs: {FRAMES: rig_frames, RIG: rig}
    params: {path: "${input}", labels: false}
  - name: keypoints
    type: sfm/Keypoints
    inputs: {FRAMES: rig_frames, RIG: rig}
    outputs: {KEYPOINTS: keypoints}
  - name: sfm
    type: sfm/PanoramicSfm
    inputs: {KEYPOINTS: keypoints, RIG: rig}
    outputs: {TRAJECTORY: world_from_base, CALIBRATED_RIG: calibrated_rig, REPORT: sfm_report, CLOUD: sparse_map}
    params: {planar: true, base_height_m: 0.0, segment_frames: "${segment_frames}"}
  - name: write
    type: sfm/WriteSfm
    inputs: {TRAJECTORY: world_from_base, RIG: calibrated_rig, REPORT: sfm_report, CLOUD: sparse_map}
    params: {dir: "${output}"}
