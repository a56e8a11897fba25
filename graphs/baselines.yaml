# The paper's two simplest baselines (Table 2), scored with the §7 metric
# on a test sequence with ground truth:
#  - NN pose:    each test image copies the label map of the training image
#                whose view overlaps its own the most;
#  - bg+fgwarp:  the labels of the most overlapping training images warped
#                into the test view (depth and colour agreement, majority
#                vote), nothing assumed to have moved.
# Both use the test frames' ground-truth poses and the training frames'
# ground-truth poses and labels: the strongest version of each baseline,
# which is how the simulator's test phases are calibrated (docs/places.md,
# "Difficulty").
#
#   rir sim kitchen --phase train --out /tmp/k_train
#   rir sim kitchen --phase test --out /tmp/k_test
#   rir run graphs/baselines.yaml --set train=/tmp/k_train \
#     --set test=/tmp/k_test --set output=/tmp/k_baselines
#
# Leaves OUTPUT/{nn_pose,bg_fgwarp}/labels/<camera>/NNNNNN.png,
# instances.yaml, label_metrics.json and summary.txt, and OUTPUT/nn_pose/
# nearest.tsv (the training image each test image copied).
graph: baselines
description: NN pose and bg+fgwarp with ground-truth poses and training labels, scored.
plugins: [sources, baselines, evaluation, core]
args:
  train: {default: ../out/demo/train, doc: "training rig sequence with ground-truth labels"}
  test: {default: ../out/demo/test, doc: "test rig sequence with ground-truth labels"}
  output: {default: ../out/baselines, doc: "result folder"}
  max_sources: {default: "60", doc: "bg+fgwarp: training images warped per test image"}
  stride: {default: "1", doc: "score every k-th test frame"}
nodes:
  - name: train
    type: sources/Auto
    outputs: {SEQUENCE: train_sequence, RIG: train_rig, INSTANCES: train_instances}
    params: {path: "${train}"}
  - name: test
    type: sources/Auto
    outputs: {SEQUENCE: test_sequence, RIG: test_rig, INSTANCES: test_instances}
    params: {path: "${test}", stride: "${stride}"}
  - name: nn_pose
    type: baselines/NearestPoseLabels
    inputs: {SEQUENCE: test_sequence, RIG: test_rig,
             TRAIN_SEQUENCE: train_sequence, TRAIN_RIG: train_rig,
             TRAIN_INSTANCES: train_instances}
    outputs: {ARTIFACTS: nn_pose_files}
    params: {output_dir: "${output}/nn_pose"}
  - name: bg_fgwarp
    type: baselines/WarpTrainingLabels
    inputs: {SEQUENCE: test_sequence, RIG: test_rig,
             TRAIN_SEQUENCE: train_sequence, TRAIN_RIG: train_rig,
             TRAIN_INSTANCES: train_instances}
    outputs: {ARTIFACTS: bg_fgwarp_files}
    params: {output_dir: "${output}/bg_fgwarp", max_sources: "${max_sources}"}
  - name: nn_pose_metrics
    type: evaluation/LabelMetrics
    inputs: {SEQUENCE: test_sequence, RIG: test_rig, TRUTH: test_instances,
             PREDICTED_FILES: nn_pose_files}
    outputs: {SUMMARY: nn_pose_summary}
    params: {match: identity, report_path: "${output}/nn_pose/label_metrics.json"}
  - name: bg_fgwarp_metrics
    type: evaluation/LabelMetrics
    inputs: {SEQUENCE: test_sequence, RIG: test_rig, TRUTH: test_instances,
             PREDICTED_FILES: bg_fgwarp_files}
    outputs: {SUMMARY: bg_fgwarp_summary}
    params: {match: identity, report_path: "${output}/bg_fgwarp/label_metrics.json"}
  - name: nn_pose_text
    type: core/WriteText
    inputs: {VALUE: nn_pose_summary}
    params: {path: "${output}/nn_pose/summary.txt"}
  - name: bg_fgwarp_text
    type: core/WriteText
    inputs: {VALUE: bg_fgwarp_summary}
    params: {path: "${output}/bg_fgwarp/summary.txt"}
