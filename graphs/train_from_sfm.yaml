# graphs/train.yaml on the poses of a finished SfM run: the same view
# selection, simulated annotation, association, propagation, place directory
# and metric, with annotation/ReadSfm reading the SfM folder instead of
# running sfm/Keypoints and sfm/PanoramicSfm again.
#
#   rir run graphs/train_from_sfm.yaml --set input=SEQ --set sfm=SFM \
#       --set output=PLACE [--set stride=K]
#
# SFM is a folder sfm/WriteSfm wrote (trajectory.txt, rig.yaml), e.g.
# train.yaml's PLACE/sfm or graphs/train_sfm.yaml's output, made from SEQ.
# ReadSfm checks it against SEQ at `stride` before the annotation: the rig's
# cameras, and a pose for every frame (interpolated within 0.2 s, as the
# annotation nodes do). On train.yaml's own PLACE/sfm, with the same stride,
# the label maps and metrics are those of train.yaml. SfM run at stride 1
# and annotation at stride K also works (the poses are looked up by
# timestamp).
#
# PLACE is the place directory of train.yaml without its sfm/ folder:
# calibrated_rig.yaml and trajectory.txt are the SfM's; place.yaml's
# made_by names SFM. The source has no FRAMES stream here: it offers
# SEQUENCE (the frames at `stride`, read one at a time by the nodes that
# need them; ReadSfm checks the SfM folder against it) and the instance
# table.
graph: train_from_sfm
description: View selection, simulated annotation, association, propagation on the poses of a finished SfM run.
plugins: [sources, annotation, evaluation, core]
args:
  input: {default: ../out/demo/train, doc: "rig sequence with ground-truth labels"}
  sfm: {default: ../out/demo/train_result/sfm, doc: "sfm/WriteSfm's folder (trajectory.txt, rig.yaml) of a run on input"}
  output: {default: ../out/demo/train_from_sfm, doc: "place directory to write"}
  stride: {default: "1", doc: "use every stride-th rig frame"}
nodes:
  - name: dataset
    type: sources/RigSequence
    outputs: {SEQUENCE: sequence, INSTANCES: gt_instances}
    params: {path: "${input}", stride: "${stride}"}
  - name: sfm
    type: annotation/ReadSfm
    inputs: {SEQUENCE: sequence}
    outputs: {TRAJECTORY: world_from_base, CALIBRATED_RIG: rig}
    params: {dir: "${sfm}"}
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
  - name: manifest
    type: annotation/PlaceManifest
    inputs: {FILES: place_files, LABELS: label_files, TOP_VIEW: top_view_file, SEQUENCE: sequence}
    params: {path: "${output}", made_by: "graphs/train_from_sfm.yaml: poses of the SfM run in ${sfm}, simulated annotator"}
  - name: metrics
    type: evaluation/LabelMetrics
    inputs: {SEQUENCE: sequence, RIG: rig, TRUTH: gt_instances, PREDICTED_FILES: label_files, TRAJECTORY: world_from_base}
    outputs: {SUMMARY: metrics_summary}
    params: {report_path: "${output}/label_metrics.json"}
  - name: write_summary
    type: core/WriteText
    inputs: {VALUE: metrics_summary}
    params: {path: "${output}/summary.txt"}
