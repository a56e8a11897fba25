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
# Leaves OUTPUT/labels/<camera>/NNNNNN.png (propagated, 16-bit global ids),
# OUTPUT/instances.yaml (global instance table), OUTPUT/local_to_global.yaml,
# OUTPUT/annotations/ (the simulated LabelMe files and coco.json),
# OUTPUT/label_metrics.json (per image and place), OUTPUT/summary.txt and
# OUTPUT/run_report.json.
#
# The reader is sources/Apc (the real labelled scene). For another dataset
# with labels and poses, change the `frames` node's type (e.g.
# sources/RigSequence for a simulator place); the rest is format-free.
graph: eval_propagation
description: Simulated annotation of chosen frames, association, propagation, metric.
plugins: [sources, annotation, evaluation, core]
args:
  input: {default: ../../shared/data/real/apc2016-shelf-scene0000/scene-0000, doc: "dataset with ground-truth labels and poses"}
  output: {default: ../out/eval_propagation, doc: "result folder"}
  annotated: {default: "0,5", doc: "ticks whose ground truth is the human annotation, comma separated"}
nodes:
  - name: frames
    type: sources/Apc
    outputs: {FRAMES: frames, RIG: rig, INSTANCES: gt_instances}
    params: {path: "${input}"}
  - name: annotate
    type: annotation/SimulatedAnnotator
    inputs: {FRAMES: frames, RIG: rig, TRUTH: gt_instances}
    outputs: {ANNOTATIONS: annotations}
    params: {ticks: "[${annotated}]"}
  - name: associate
    type: annotation/AssociateInstances
    inputs: {FRAMES: frames, RIG: rig, ANNOTATIONS: annotations}
    outputs: {ASSOCIATION: association, LABELS: annotated_labels}
  - name: propagate
    type: annotation/PropagateLabels
    inputs: {FRAMES: frames, RIG: rig, LABELS: annotated_labels}
    outputs: {PROPAGATED: propagated}
    params: {include_annotated: false}
  - name: write
    type: annotation/WriteResults
    inputs: {LABELS: propagated, ASSOCIATION: association, ANNOTATIONS: annotations}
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
