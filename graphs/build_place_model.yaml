# The place model (paper §5; design §1 step 6, §6) of an existing place
# directory, without SfM, annotation and propagation again:
#
#   rir run graphs/build_place_model.yaml --set input=SEQ --set place=PLACE
#
# SEQ is the training sequence the place was made from (place.yaml
# `sequence:`), read at the training `stride` (label maps exist for those
# frames only). PLACE is a place directory graphs/train.yaml (or
# train_from_sfm.yaml, train_gt_poses.yaml) wrote. The graph reads its
# trajectory, calibrated rig and propagated labels (annotation/ReadPlace,
# which removes place.yaml first: the place is unfinished until the new
# manifest is written), builds the keyframe set, the background OctoMap
# with its labels, the object library and the dense labelled cloud, and
# writes place.yaml last with the old entries and the new model.
graph: build_place_model
description: Keyframes, background OctoMap, object library and dense cloud of an existing place directory.
plugins: [sources, annotation, place, background, objects]
args:
  input: {default: ../out/demo/train, doc: "the place's training rig sequence"}
  place: {default: ../out/demo/train_result, doc: "place directory to complete"}
  stride: {default: "1", doc: "the training run's stride"}
nodes:
  - name: frames
    type: sources/RigSequence
    outputs: {SEQUENCE: sequence}
    params: {path: "${input}", stride: "${stride}", labels: false}
  - name: read
    type: annotation/ReadPlace
    inputs: {SEQUENCE: sequence}
    outputs: {TRAJECTORY: world_from_base, CALIBRATED_RIG: rig, LABELS: label_files, FILES: place_files}
    params: {dir: "${place}", rebuild: true}
  - name: keyframes
    type: place/SelectKeyframes
    inputs: {SEQUENCE: sequence, RIG: rig, TRAJECTORY: world_from_base, LABELS: label_files}
    outputs: {ARTIFACTS: keyframe_files}
    params: {dir: "${place}/keyframes"}
  - name: background
    type: background/BuildBackground
    inputs: {SEQUENCE: sequence, RIG: rig, TRAJECTORY: world_from_base, LABELS: label_files}
    outputs: {ARTIFACTS: background_files}
    params: {bt_path: "${place}/background.bt"}
  - name: objects
    type: objects/BuildLibrary
    inputs: {SEQUENCE: sequence, RIG: rig, TRAJECTORY: world_from_base, LABELS: label_files}
    outputs: {ARTIFACTS: object_files}
    params: {dir: "${place}/objects"}
  - name: cloud
    type: place/DenseCloud
    inputs: {SEQUENCE: sequence, RIG: rig, TRAJECTORY: world_from_base, LABELS: label_files}
    outputs: {ARTIFACTS: cloud_file}
    params: {path: "${place}/cloud.ply"}
  - name: manifest
    type: annotation/PlaceManifest
    inputs: {FILES: place_files, LABELS: label_files, KEYFRAMES: keyframe_files, BACKGROUND: background_files, OBJECTS: object_files, CLOUD: cloud_file, SEQUENCE: sequence}
    params: {path: "${place}", made_by: "graphs/build_place_model.yaml"}
