# The training pipeline (paper §4.3–4.4 and the place model of §5):
#   rig sequence -> panoramic SfM -> view selection -> simulated annotation
#   -> instance association -> label propagation -> place model (keyframes,
#   background OctoMap, object library, dense cloud) -> place directory +
#   §7 metric of the propagation.
#
#   rir run graphs/train.yaml --set input=SEQ --set output=PLACE
#
# SEQ is a rig sequence with ground-truth labels and instances.yaml (e.g.
# `rir sim demo --phase train --out SEQ`): the ground truth of the selected
# views plays the human annotator, and the ground truth of every training
# image scores the propagation. Poses and rig calibration come from SfM, not
# from the ground truth (graphs/train_gt_poses.yaml is the same chain on the
# ground-truth poses, to tell SfM error from annotation error).
#
# PLACE is the place directory (design §6, docs/architecture.md "The place
# directory"): place.yaml (the manifest, written last), calibrated_rig.yaml,
# trajectory.txt, selection.yaml, annotations/<camera>/NNNNNN.json (LabelMe)
# + annotations/coco.json, instances.yaml, local_to_global.yaml,
# labels/<camera>/NNNNNN.png, sfm/{trajectory.txt,rig.yaml,cloud.ply,
# report.json}, top_view.png, and the place model testing reads:
# keyframes/ (a rig sequence of the keyframes with SfM poses and labels),
# background.bt + background_labels.bin (OctoMap of the unmovable
# structure and its labels), objects/ (the SIFT-cluster object library),
# cloud.ply (dense, coloured, instance ids); besides, label_metrics.json
# and summary.txt. graphs/build_place_model.yaml rebuilds the place model
# of a finished place without SfM.
#
# Data flow: the source's FRAMES stream feeds SfM; its SEQUENCE (the same
# frames, re-readable, selected once at `stride`) is the second pass of the
# annotation nodes and the metric, which read it one frame at a time: they
# hold the annotated views and one more frame, not the sequence. The
# writers emit records of their files (ARTIFACTS); annotation/PlaceManifest
# takes them and writes place.yaml last.
graph: train
description: SfM, view selection, simulated annotation, association, propagation, place directory, metric.
plugins: [sources, sfm, annotation, place, background, objects, evaluation, core]
args:
  input: {default: ../out/demo/train, doc: "rig sequence with ground-truth labels"}
  output: {default: ../out/demo/train_result, doc: "place directory to write"}
  stride: {default: "1", doc: "use every stride-th rig frame"}
nodes:
  - name: frames
    type: sources/RigSequence
    outputs: {FRAMES: frames, SEQUENCE: sequence, RIG: nominal_rig, INSTANCES: gt_instances}
    params: {path: "${input}", stride: "${stride}", labels: false}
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
    outputs: {ARTIFACTS: sfm_files}
    params: {dir: "${output}/sfm"}
  - name: select
    type: annotation/SelectViews
    inputs: {SEQUENCE: sequence, RIG: rig, TRAJECTORY: world_from_base}
    outputs: {SELECTION: selection, ARTIFACTS: top_view_file}
    params: {pixel_stride: 1, stop_at_coverage: 0.99, top_view_path: "${output}/top_view.png"}
  - name: annotate
    type: annotation/SimulatedAnnotator
    inputs: {SEQUENCE: sequence, RIG: rig, TRUTH: gt_instances, SELECTION: selection}
    outputs: {ANNOTATIONS: annotations}
  - name: associate
    type: annotation/AssociateInstances
    inputs: {SEQUENCE: sequence, RIG: rig, TRAJECTORY: world_from_base, ANNOTATIONS: annotations}
    outputs: {ASSOCIATION: association, LABELS: annotated_labels}
  - name: propagate
    type: annotation/PropagateLabels
    inputs: {SEQUENCE: sequence, RIG: rig, TRAJECTORY: world_from_base, LABELS: annotated_labels}
    outputs: {ARTIFACTS: label_files}
    params: {output_dir: "${output}"}
  - name: place
    type: annotation/WriteResults
    inputs: {RIG: rig, TRAJECTORY: world_from_base, ASSOCIATION: association, ANNOTATIONS: annotations, SELECTION: selection}
    outputs: {ARTIFACTS: place_files}
    params: {path: "${output}"}
  - name: keyframes
    type: place/SelectKeyframes
    inputs: {SEQUENCE: sequence, RIG: rig, TRAJECTORY: world_from_base, LABELS: label_files}
    outputs: {ARTIFACTS: keyframe_files}
    params: {dir: "${output}/keyframes"}
  - name: background
    type: background/BuildBackground
    inputs: {SEQUENCE: sequence, RIG: rig, TRAJECTORY: world_from_base, LABELS: label_files}
    outputs: {ARTIFACTS: background_files}
    params: {bt_path: "${output}/background.bt"}
  - name: objects
    type: objects/BuildLibrary
    inputs: {SEQUENCE: sequence, RIG: rig, TRAJECTORY: world_from_base, LABELS: label_files}
    outputs: {ARTIFACTS: object_files}
    params: {dir: "${output}/objects"}
  - name: cloud
    type: place/DenseCloud
    inputs: {SEQUENCE: sequence, RIG: rig, TRAJECTORY: world_from_base, LABELS: label_files}
    outputs: {ARTIFACTS: cloud_file}
    params: {path: "${output}/cloud.ply"}
  - name: manifest
    type: annotation/PlaceManifest
    inputs: {FILES: place_files, LABELS: label_files, SFM: sfm_files, TOP_VIEW: top_view_file, KEYFRAMES: keyframe_files, BACKGROUND: background_files, OBJECTS: object_files, CLOUD: cloud_file, SEQUENCE: sequence}
    params: {path: "${output}", made_by: "graphs/train.yaml: panoramic SfM poses, simulated annotator"}
  - name: metrics
    type: evaluation/LabelMetrics
    inputs: {SEQUENCE: sequence, RIG: rig, TRUTH: gt_instances, PREDICTED_FILES: label_files, TRAJECTORY: world_from_base}
    outputs: {SUMMARY: metrics_summary}
    params: {report_path: "${output}/label_metrics.json"}
  - name: write_summary
    type: core/WriteText
    inputs: {VALUE: metrics_summary}
    params: {path: "${output}/summary.txt"}
