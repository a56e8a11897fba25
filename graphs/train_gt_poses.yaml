# graphs/train.yaml without SfM: view selection, simulated annotation,
# association and propagation on the dataset's ground-truth poses and true
# rig (the source's TRUE_RIG: a simulator sequence's rig_groundtruth.yaml,
# which rendered the images; other datasets' own rig). The place's
# calibrated_rig.yaml is that rig, as SfM's calibration would estimate it,
# so the place model and the test localise with the cameras that took the
# images. Comparing its figures with train.yaml's tells the error SfM adds
# from the error of the annotation stage itself.
#
#   rir run graphs/train_gt_poses.yaml --set input=SEQ --set output=PLACE
#
# Leaves the same place directory as train.yaml, without sfm/; its
# trajectory.txt holds SEQ's ground-truth poses, so
# graphs/build_place_model.yaml completes it as it does a trained place. The source has no
# FRAMES stream here: it offers SEQUENCE (the frames at `stride`, read one
# at a time by the nodes that need them), the rig and the instance table.
graph: train_gt_poses
description: View selection, simulated annotation, association, propagation on ground-truth poses.
plugins: [sources, annotation, evaluation, core]
args:
  input: {default: ../out/demo/train, doc: "rig sequence with ground-truth labels and poses"}
  output: {default: ../out/demo/train_gt_poses, doc: "place directory to write"}
  stride: {default: "1", doc: "use every stride-th rig frame"}
nodes:
  - name: dataset
    type: sources/Auto
    outputs: {SEQUENCE: sequence, TRUE_RIG: rig, INSTANCES: gt_instances, GROUNDTRUTH: world_from_base}
    params: {path: "${input}", stride: "${stride}"}
  - name: select
    type: annotation/SelectViews
    inputs: {SEQUENCE: sequence, RIG: rig}
    outputs: {SELECTION: selection, ARTIFACTS: top_view_file}
    params: {pixel_stride: 1, stop_at_coverage: 0.99, top_view_path: "${output}/top_view.png"}
  - name: annotate
    type: annotation/SimulatedAnnotator
    inputs: {SEQUENCE: sequence, RIG: rig, TRUTH: gt_instances, SELECTION: selection}
    outputs: {ANNOTATIONS: annotations}
  - name: associate
    type: annotation/AssociateInstances
    inputs: {SEQUENCE: sequence, RIG: rig, ANNOTATIONS: annotations}
    outputs: {ASSOCIATION: association, LABELS: annotated_labels}
  - name: propagate
    type: annotation/PropagateLabels
    inputs: {SEQUENCE: sequence, RIG: rig, LABELS: annotated_labels}
    outputs: {ARTIFACTS: label_files}
    params: {output_dir: "${output}"}
  - name: place
    type: annotation/WriteResults
    inputs: {RIG: rig, TRAJECTORY: world_from_base, ASSOCIATION: association, ANNOTATIONS: annotations, SELECTION: selection}
    outputs: {ARTIFACTS: place_files}
    params: {path: "${output}"}
  - name: manifest
    type: annotation/PlaceManifest
    inputs: {FILES: place_files, LABELS: label_files, TOP_VIEW: top_view_file, SEQUENCE: sequence}
    params: {path: "${output}", made_by: "graphs/train_gt_poses.yaml: ground-truth poses, simulated annotator"}
  - name: metrics
    type: evaluation/LabelMetrics
    inputs: {SEQUENCE: sequence, RIG: rig, TRUTH: gt_instances, PREDICTED_FILES: label_files}
    outputs: {SUMMARY: metrics_summary}
    params: {report_path: "${output}/label_metrics.json"}
  - name: write_summary
    type: core/WriteText
    inputs: {VALUE: metrics_summary}
    params: {path: "${output}/summary.txt"}
