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
# ReadSfm checks it against SEQ at `stride` before anything runs: the rig's
# cameras, and a pose for every frame (interpolated within 0.2 s, as the
# annotation nodes do). On train.yaml's own PLACE/sfm, with the same stride,
# the label maps and metrics are those of train.yaml. SfM run at stride 1
# and annotation at stride K also works (the poses are looked up by
# timestamp).
#
# PLACE is the place directory of train.yaml without its sfm/ folder:
# calibrated_rig.yaml and trajectory.txt are the SfM's; place.yaml's
# made_by names SFM. The source reads one frame (`last: 0`): it is there for
# the instance table; the annotation nodes read SEQ themselves.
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
    outputs: {FRAMES: unused_frames, INSTANCES: gt_instances}
    params: {path: "${input}", last: 0}
  - name: sfm
    type: annotation/ReadSfm
    outputs: {TRAJECTORY: world_from_base, CALIBRATED_RIG: rig}
    params: {dir: "${sfm}", dataset: "${input}", dataset_stride: "${stride}"}
  - name: select
    type: annotation/SelectViews
    inputs: {RIG: rig, TRAJECTORY: world_from_base}
    outputs: {SELECTION: selection}
    params: {dataset: "${input}", dataset_stride: "${stride}", pixel_stride: 1, stop_at_coverage: 0.99, top_view_path: "${output}/top_view.png"}
  - name: annotate
    type: annotation/SimulatedAnnotator
    inputs: {RIG: rig, TRUTH: gt_instances, SELECTION: selection}
    outputs: {ANNOTATIONS: annotations}
    params: {dataset: "${input}", dataset_stride: "${stride}"}
  - name: associate
    type: annotation/AssociateInstances
    inputs: {RIG: rig, TRAJECTORY: world_from_base, ANNOTATIONS: annotations}
    outputs: {ASSOCIATION: association, LABELS: annotated_labels}
    params: {dataset: "${input}", dataset_stride: "${stride}"}
  - name: propagate
    type: annotation/PropagateLabels
    inputs: {RIG: rig, TRAJECTORY: world_from_base, LABELS: annotated_labels}
    outputs: {PROPAGATED_DIR: labels_dir}
    params: {dataset: "${input}", dataset_stride: "${stride}", output_dir: "${output}"}
  - name: place
    type: annotation/WriteResults
    inputs: {RIG: rig, TRAJECTORY: world_from_base, PROPAGATED_DIR: labels_dir, ASSOCIATION: association, ANNOTATIONS: annotations, SELECTION: selection}
    params: {path: "${output}", place_manifest: true, sequence: "${input}", top_view: top_view.png, made_by: "graphs/train_from_sfm.yaml: poses of the SfM run in ${sfm}, simulated annotator"}
  - name: metrics
    type: evaluation/LabelMetrics
    inputs: {RIG: rig, TRUTH: gt_instances, PREDICTED_DIR: labels_dir, TRAJECTORY: world_from_base}
    outputs: {SUMMARY: metrics_summary}
    params: {dataset: "${input}", dataset_stride: "${stride}", report_path: "${output}/label_metrics.json"}
  - name: write_summary
    type: core/WriteText
    inputs: {VALUE: metrics_summary}
    params: {path: "${output}/summary.txt"}
