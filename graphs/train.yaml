# The training pipeline so far (paper §4.3–4.4, issue 6 item 9):
#   rig sequence -> panoramic SfM -> view selection -> simulated annotation
#   -> instance association -> label propagation -> results + §7 metric.
#
#   rir run graphs/train.yaml --set input=SEQ --set output=DIR
#
# SEQ is a rig sequence with ground-truth labels and instances.yaml (e.g.
# `rir sim demo --phase train --out SEQ`): the ground truth of the selected
# views plays the human annotator, and the ground truth of every training
# image scores the propagation. Poses and rig calibration come from SfM, not
# from the ground truth. Leaves DIR/sfm/{trajectory.txt,rig.yaml,cloud.ply,
# report.json}, DIR/labels/<camera>/NNNNNN.png, DIR/instances.yaml,
# DIR/annotations/, DIR/label_metrics.json, DIR/summary.txt and
# DIR/top_view.png. Not yet: the place directory with place.yaml (design §6).
graph: train
description: SfM, view selection, simulated annotation, association, propagation, metric.
plugins: [sources, sfm, annotation, evaluation, core]
args:
  input: {default: ../out/demo/train, doc: "rig sequence with ground-truth labels"}
  output: {default: ../out/demo/train_result, doc: "result folder"}
nodes:
  - name: frames
    type: sources/RigSequence
    outputs: {FRAMES: frames, RIG: nominal_rig, INSTANCES: gt_instances}
    params: {path: "${input}"}
  - name: keypoints
    type: sfm/Keypoints
    inputs: {FRAMES: frames, RIG: nominal_rig}
    outputs: {KEYPOINTS: keypoints}
  - name: sfm
    type: sfm/PanoramicSfm
    inputs: {KEYPOINTS: keypoints, RIG: nominal_rig}
    outputs: {TRAJECTORY: world_from_base, CALIBRATED_RIG: rig, REPORT: sfm_report, CLOUD: sparse_map}
    params: {planar: true}
  - name: write_sfm
    type: sfm/WriteSfm
    inputs: {TRAJECTORY: world_from_base, RIG: rig, REPORT: sfm_report, CLOUD: sparse_map}
    params: {dir: "${output}/sfm"}
  - name: select
    type: annotation/SelectViews
    inputs: {FRAMES: frames, RIG: rig, TRAJECTORY: world_from_base}
    outputs: {SELECTION: selection}
    params: {pixel_stride: 2, top_view_path: "${output}/top_view.png"}
  - name: annotate
    type: annotation/SimulatedAnnotator
    inputs: {FRAMES: frames, RIG: rig, TRUTH: gt_instances, SELECTION: selection}
    outputs: {ANNOTATIONS: annotations}
  - name: associate
    type: annotation/AssociateInstances
    inputs: {FRAMES: frames, RIG: rig, TRAJECTORY: world_from_base, ANNOTATIONS: annotations}
    outputs: {ASSOCIATION: association, LABELS: annotated_labels}
  - name: propagate
    type: annotation/PropagateLabels
    inputs: {FRAMES: frames, RIG: rig, TRAJECTORY: world_from_base, LABELS: annotated_labels}
    outputs: {PROPAGATED: propagated}
  - name: write
    type: annotation/WriteResults
    inputs: {FRAMES: frames, LABELS: propagated, ASSOCIATION: association, ANNOTATIONS: annotations, SELECTION: selection}
    params: {path: "${output}"}
  - name: metrics
    type: evaluation/LabelMetrics
    inputs: {FRAMES: frames, RIG: rig, TRUTH: gt_instances, PREDICTED: propagated}
    outputs: {SUMMARY: metrics_summary}
    params: {report_path: "${output}/label_metrics.json"}
  - name: write_summary
    type: core/WriteText
    inputs: {VALUE: metrics_summary}
    params: {path: "${output}/summary.txt"}
