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
# Any dataset with ground-truth labels and poses works: sources/Auto detects
# the format (APC scene, a simulator rig
# sequence, ...). Leaves OUTPUT/labels/<camera>/NNNNNN.png (propagated,
# 16-bit global ids), OUTPUT/instances.yaml (global instance table),
# OUTPUT/local_to_global.yaml, OUTPUT/annotations/ (the simulated LabelMe
# files and coco.json), OUTPUT/place.yaml, OUTPUT/label_metrics.json (per
# image and place), OUTPUT/summary.txt and OUTPUT/run_report.json.
#
# The source has no FRAMES stream here: it offers SEQUENCE, the rig and the
# instance table, and the other nodes read SEQUENCE frame by frame, so memory
# does not grow with the number of frames.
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
    outputs: {SEQUENCE: sequence, RIG: rig, INSTANCES: gt_instances}
    params: {path: "${input}"}
  - name: annotate
    type: annotation/SimulatedAnnotator
    inputs: {SEQUENCE: sequence, RIG: rig, TRUTH: gt_instances}
    outputs: {ANNOTATIONS: annotations}
    params: {ticks: "[${annotated}]"}
  - name: associate
    type: annotation/AssociateInstances
    inputs: {SEQUENCE: sequence, RIG: rig, ANNOTATIONS: annotations}
    outputs: {ASSOCIATION: association, LABELS: annotated_labels}
  - name: propagate
    type: annotation/PropagateLabels
    inputs: {SEQUENCE: sequence, RIG: rig, LABELS: annotated_labels}
    outputs: {ARTIFACTS: label_files}
    params: {include_annotated: false, output_dir: "${output}"}
  - name: write
    type: annotation/WriteResults
    inputs: {ASSOCIATION: association, ANNOTATIONS: annotations}
    outputs: {ARTIFACTS: place_files}
    params: {path: "${output}"}
  - name: manifest
    type: annotation/PlaceManifest
    inputs: {FILES: place_files, LABELS: label_files}
    params: {path: "${output}", made_by: "graphs/eval_propagation.yaml: dataset poses, ground truth of the annotated ticks"}
  - name: metrics
    type: evaluation/LabelMetrics
    inputs: {SEQUENCE: sequence, RIG: rig, TRUTH: gt_instances, PREDICTED_FILES: label_files}
    outputs: {SUMMARY: metrics_summary}
    params: {report_path: "${output}/label_metrics.json"}
  - name: write_summary
    type: core/WriteText
    inputs: {VALUE: metrics_summary}
    params: {path: "${output}/summary.txt"}
