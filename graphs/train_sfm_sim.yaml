# Panoramic SfM of a simulated place rendered on the fly (no rig sequence on
# disk: the tea area at 640x480 would be ~61 GB): sim/RenderPlace ->
# sfm/Keypoints -> sfm/PanoramicSfm -> sfm/WriteSfm, the same SfM as
# graphs/train_sfm.yaml, starting from the nominal rig. The ground truth is
# written beside the result as a rig sequence without images, so the run is
# scored without the images:
#
#   rir run graphs/train_sfm_sim.yaml --threads 2 --set place=demo \
#       --set resolution=320x240 --set max_frames=40 --set output=DIR
#   rir_eval_sfm [--pairs] DIR/truth DIR
#
# Leaves DIR/trajectory.txt, DIR/rig.yaml (calibrated), DIR/cloud.ply,
# DIR/report.json, DIR/run_report.json and DIR/truth/{rig.yaml (nominal),
# rig_groundtruth.yaml, groundtruth.txt, frames.txt}. The truth is written
# after the streams end (it is a side node fed by the source).
# Memory: at most max_ticks_in_flight (2 * threads + 2) rendered frames exist
# at once (the scheduler's back-pressure), so rendering ahead of the
# keypoints stage holds ~6 frames, not the place; what grows with the place
# is what sfm/PanoramicSfm collects and keeps (plugins/sfm/MEASUREMENTS.md,
# Memory). tools/bench/sfm_tea.sh runs this graph on the tea area.
graph: train_sfm_sim
description: Panoramic RGB-D SfM of a simulated place rendered on the fly, with its ground truth.
plugins: [sim, sfm]
args:
  place: {default: demo, doc: "built-in place (demo, kitchen, office, tea_area, meeting_place) or place file"}
  output: {default: ../out/train_sfm_sim, doc: "result folder (the truth goes to OUTPUT/truth)"}
  resolution: {default: 640x480, doc: "image size WIDTHxHEIGHT"}
  stride: {default: "1", doc: "keep every stride-th frame of the path"}
  max_frames: {default: "0", doc: "stop after this many rig frames (0 = the whole place)"}
  seed: {default: "1", doc: "rig perturbation and sensor noise seed (as rir sim --seed)"}
  threads: {default: "1", doc: "renderer threads (cameras of a frame in parallel)"}
  segment_frames: {default: "1000", doc: "frames per SfM segment"}
nodes:
  - name: frames
    type: sim/RenderPlace
    outputs: {FRAMES: rig_frames, RIG: rig, TRUE_RIG: true_rig, TRUTH: truth}
    params:
      place: "${place}"
      phase: train
      resolution: "${resolution}"
      stride: "${stride}"
      max_frames: "${max_frames}"
      seed: "${seed}"
      threads: "${threads}"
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
  - name: write_truth
    type: sim/WriteGroundTruth
    inputs: {RIG: rig, TRUE_RIG: true_rig, TRUTH: truth}
    params: {dir: "${output}/truth"}
