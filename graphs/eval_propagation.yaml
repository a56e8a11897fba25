# Label propagation against ground truth (issue 6, item 10; paper §4.4/§7).
#
# The ground-truth labels of the `annotated` frames play the human: the
# simulated annotator turns them into LabelMe polygons with local ids and
# loosely written names. Association links the polygons across those frames,
# propagation warps them with the dataset's poses into every other frame, and
# the paper's per-pixel metric compares the result with the ground truth of
# those other frames.
#
#   rir run graphs/eval_propagation.yaml \
#     --set input=../shared/data/real/apc2016-shelf-scene0000/scene-0000 \
#     --set annotated=0,5 --set output=/tmp/eval_apc
#
# Any dataset with ground-truth labels and poses works: sources/Auto and the
# nodes' `dataset` param detect the format (APC scene, a simulator rig
# sequence, ...). Leaves OUTPUT/labels/<camera>/NNNNNN.png (propagated,
# 16-bit global ids), OUTPUT/instances.yaml (global instance table),
# OUTPUT/local_to_global.yaml, OUTPUT/annotations/ (the simulated LabelMe
# files and coco.json), OUTPUT/place.yaml, OUTPUT/label_metrics.json (per
# image and place), OUTPUT/summary.txt and OUTPUT/run_report.json.
#
# The source reads one frame (`last: 0`) for the rig and the instance table;
# the other nodes read INPUT frame by frame, so memory does not grow with the
# number of frames.
graph: eval_propagation
description: Simulated annotation of chosen frames, association, propagation, metric.
plugins: [sources, annotation, evaluation, core]
args:
  input: {default: ../../shared/data/real/apc2016-shelf-scene0000/scene-0000, doc: "dataset with ground-truth labels and poses"}
  output: {default: ../out/eval_propagation, doc: "result folder"}
  annotated: {default: "0,5", doc: "ticks whose ground truth is the human annotation, comma separated"}
nodes:
  - name: dataset
    type: sources/Auto
    outputs: {FRAMES: unused_frames, RIG: rig, INSTANCES: gt_instances}
    params: {path: "${input}", last: 0}
  - name: annotate
    type: annotation/SimulatedAnnotator
    inputs: {RIG: rig, TRUTH: gt_instances}
    outputs: {ANNOTATIONS: annotations}
    params: {dataset: "${input}", ticks: "[${annotated}]"}
  - name: associate
    type: annotation/AssociateInstances
    inputs: {RIG: rig, ANNOTATIONS: annotations}
    outputs: {ASSOCIATION: association, LABELS: annotated_labels}
    params: {dataset: "${input}"}
  - name: propagate
    type: annotation/PropagateLabels
    inputs: {RIG: rig, LABELS: annotated_labels}
    outputs: {PROPAGATED_DIR: labels_dir}
    params: {dataset: "${input}", include_annotated: false, output_dir: "${output}"}
  - name: write
    type: annotation/WriteResults
    inputs: {PROPAGATED_DIR: labels_dir, ASSOCIATION: association, ANNOTATIONS: annotations}
    params: {path: "${output}", place_manifest: true, made_by: "graphs/eval_propagation.yaml: dataset poses, ground truth of the annotated ticks"}
  - name: metrics
    type: evaluation/LabelMetrics
    inputs: {RIG: rig, TRUTH: gt_instances, PREDICTED_DIR: labels_dir}
    outputs: {SUMMARY: metrics_summary}
    params: {dataset: "${input}", report_path: "${output}/label_metrics.json"}
  - name: write_summary
    type: core/WriteText
    inputs: {VALUE: metrics_summary}
    params: {path: "${output}/summary.txt"}
