#!/bin/bash
# The testing phase on real RGB-D data (issue "testing phase", goal "real
# data"), from the samples in ../shared/data/real/:
#  (a) APC 2016 shelf scene: a place from views 0-4 (dataset poses, the
#      ground-truth labels as the simulated annotator's input, the
#      unlabelled shelf as one unmovable instance), the test on views 5-9
#      from view 5's pose perturbed by 3 cm and 3 deg, 6-DoF motion;
#      localisation error against the dataset's poses, recall/precision
#      against its labels, beside bg+fgwarp (graphs/baselines.yaml) with the
#      dataset poses and labels;
#  (b) 7-Scenes redkitchen clip a: a place from frames 8-37 (everything
#      one unmovable "room": the dataset has no labels), the test on 38-57
#      from the same perturbed start; localisation error against ground
#      truth, beside Open3D's RGB-D odometry from the same start
#      (tools/open3d_odometry.py, when python3-open3d is installed).
#
#   tools/real_data.sh [OUT]        (default /tmp/rir_real; build/ binaries)
#
# Prints one line per run and leaves every run's folder under OUT.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-/tmp/rir_real}"
data="${RIR_DATA_DIR:-$here/../shared/data/real}"
rir="${RIR:-$here/build/bin/rir}"
export RIR_PLUGIN_PATH="${RIR_PLUGIN_PATH:-$here/build/plugins}"
apc="$data/apc2016-shelf-scene0000/scene-0000"
seven="$data/7scenes-redkitchen-a"
for d in "$apc" "$seven"; do
  [ -d "$d" ] || { echo "real_data.sh: $d not found (set RIR_DATA_DIR)" >&2; exit 2; }
done
mkdir -p "$out"
perturb=(--set localize.perturb_m=0.03 --set localize.perturb_deg=3)

run() {  # name, log, command...
  local name="$1" log="$2"; shift 2
  if ! "$@" > "$log" 2>&1; then
    echo "real_data.sh: $name failed, see $log:" >&2
    tail -3 "$log" >&2
    exit 1
  fi
}

place() {  # train sequence, place dir, unmovable category
  rm -rf "$2"
  run "training $2" "$2.train.log" "$rir" run "$here/graphs/train_gt_poses.yaml" \
    --set input="$1" --set output="$2" --set "associate.unmovable=[$3]"
  run "place model $2" "$2.build.log" "$rir" run \
    "$here/graphs/build_place_model.yaml" --set input="$1" --set place="$2"
}

test_run() {  # name: place NAME_place, test sequence NAME_test -> NAME_test_run
  run "$1 test" "$out/$1_test_run.log" "$rir" run "$here/graphs/test.yaml" \
    --set place="$out/$1_place" --set input="$out/$1_test" \
    --set output="$out/$1_test_run" --set localize.motion=rigid "${perturb[@]}"
}

# (a) APC. The shelf: pixels without an object label, except within 3 px of
# depth nearer than 0.2 m (the gripper in front of the camera).
run convert "$out/convert.log" "$rir" convert "$apc" "$out/apc_train" --last 4 \
  --overwrite --quiet --label-rest shelf --rest-min-depth-m 0.2
run convert "$out/convert.log" "$rir" convert "$apc" "$out/apc_train_truth" \
  --last 4 --overwrite --quiet
run convert "$out/convert.log" "$rir" convert "$apc" "$out/apc_test" --first 5 \
  --overwrite --quiet
place "$out/apc_train" "$out/apc_place" shelf
test_run apc
run "APC baselines" "$out/apc_baselines.log" "$rir" run \
  "$here/graphs/baselines.yaml" --set train="$out/apc_train_truth" \
  --set test="$out/apc_test" --set output="$out/apc_baselines"
echo "APC views 5-9, rir:        $(cat "$out/apc_test_run/localization.txt")"
echo "APC views 5-9, rir:        $(cat "$out/apc_test_run/summary.txt")"
echo "APC bg+fgwarp (truth):     $(cat "$out/apc_baselines/bg_fgwarp/summary.txt")"
echo "APC NN pose (truth):       $(cat "$out/apc_baselines/nn_pose/summary.txt")"

# (b) 7-Scenes.
run convert "$out/convert.log" "$rir" convert "$seven" "$out/7s_train" --last 29 \
  --overwrite --quiet --label-rest room
run convert "$out/convert.log" "$rir" convert "$seven" "$out/7s_test" --first 30 \
  --overwrite --quiet
place "$out/7s_train" "$out/7s_place" room
test_run 7s
echo "7-Scenes 38-57, rir:       $(cat "$out/7s_test_run/localization.txt")"
if /usr/bin/python3 -c "import open3d" 2> /dev/null; then
  echo "7-Scenes 38-57, $(/usr/bin/python3 "$here/tools/open3d_odometry.py" \
    "$out/7s_test" "$out/7s_open3d.tsv" --perturb-m 0.03 --perturb-deg 3)"
else
  echo "7-Scenes 38-57, open3d odometry: skipped (python3-open3d not installed)"
fi
