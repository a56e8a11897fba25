# The testing phase (paper §5): a robot back in a trained place labels
# every pixel of a new sequence with the place's instances, or 0 where it
# cannot (new objects, unexplained regions).
#
#   rir run graphs/test.yaml --set place=PLACE --set input=SEQ --set output=OUT
#
# PLACE is a place directory from graphs/train.yaml (or
# graphs/build_place_model.yaml): its keyframes, object library, calibrated
# rig and instance table. SEQ is a test rig sequence of the same rig
# (`rir sim PLACE --phase test`); with ground truth, the run is scored.
#
# Per frame: recognition/ExtractFeatures lifts the SIFT of every camera
# (in parallel, ahead of the serial tracking), recognition/Localize refines
# the base pose from the previous
# frame's (the first from the sequence's ground truth, mapped into the
# place's world: initial_pose: truth; or initial_pose: given with
# initial_x_m/initial_y_m/initial_yaw_deg; planar motion unless
# --set localize.motion=rigid, for a hand-held or arm-mounted camera:
# tools/real_data.sh), recognition/LabelFrames warps the keyframes'
# labels (background and objects that stayed) and recognises objects
# against the library, recognition/ConservativePropagation shrinks the
# labels and grows them back along colour, normal and depth (paper §5.3;
# --set propagate.enabled=false for the labels before it), and
# recognition/WriteTestRun writes
# OUT/labels/<camera>/NNNNNN.png, instances.yaml, trajectory.txt,
# frames.jsonl (per-frame localisation, objects with 6D pose, stage times)
# and test_report.json; evaluation/LabelMetrics scores the labels
# (OUT/label_metrics.json, OUT/summary.txt), OUT/localization.txt holds the
# localisation line.
graph: test
description: Localisation, background subtraction, object recognition and scoring of a test sequence.
plugins: [sources, recognition, evaluation, core]
args:
  place: {default: ../out/demo/train_result, doc: "trained place directory"}
  input: {default: ../out/demo/test, doc: "test rig sequence"}
  output: {default: ../out/demo/test_result, doc: "result folder"}
  initial_pose: {default: truth, doc: "truth or given"}
  stride: {default: "1", doc: "use every stride-th test frame"}
nodes:
  - name: frames
    type: sources/RigSequence
    outputs: {FRAMES: frames, SEQUENCE: sequence, RIG: rig, INSTANCES: gt_instances}
    params: {path: "${input}", stride: "${stride}"}
  - name: features
    type: recognition/ExtractFeatures
    inputs: {FRAMES: frames, RIG: rig}
    outputs: {FEATURED: featured}
    params: {place: "${place}"}
  - name: localize
    type: recognition/Localize
    inputs: {FEATURED: featured, RIG: rig}
    outputs: {LOCALIZED: localized}
    params: {place: "${place}", initial_pose: "${initial_pose}"}
  - name: label
    type: recognition/LabelFrames
    inputs: {LOCALIZED: localized}
    outputs: {LABELLED: labelled}
    params: {place: "${place}"}
  - name: propagate
    type: recognition/ConservativePropagation
    inputs: {LABELLED: labelled}
    outputs: {RESULTS: results}
    params: {place: "${place}"}
  - name: write
    type: recognition/WriteTestRun
    inputs: {RESULTS: results, RIG: rig}
    outputs: {ARTIFACTS: test_files, SUMMARY: localization_summary}
    params: {place: "${place}", output_dir: "${output}", input: "${input}"}
  - name: metrics
    type: evaluation/LabelMetrics
    inputs: {SEQUENCE: sequence, RIG: rig, TRUTH: gt_instances, PREDICTED_FILES: test_files}
    outputs: {SUMMARY: metrics_summary}
    params: {report_path: "${output}/label_metrics.json"}
  - name: write_summary
    type: core/WriteText
    inputs: {VALUE: metrics_summary}
    params: {path: "${output}/summary.txt"}
  - name: write_localization
    type: core/WriteText
    inputs: {VALUE: localization_summary}
    params: {path: "${output}/localization.txt"}
