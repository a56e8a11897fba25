#!/usr/bin/env bash
# The README's main job on the built-in demo place: install, build, simulate,
# train (SfM -> view selection -> simulated annotation -> association ->
# propagation -> place model), then print SfM accuracy and the paper's
# recall/precision.
#
# The paper's testing phase (localisation, background subtraction,
# recognition, conservative propagation) is not built yet: this job runs the most complete
# chain the project has: the table it prints is the propagation of the
# training labels (paper §4.4) and the paper's NN pose and bg+fgwarp
# baselines on the test phase, scored with the §7 metric.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${RIR_BUILD_DIR:-$ROOT/build}"
OUT="${RIR_DEMO_OUT:-$ROOT/out/demo}"
RES="${RIR_DEMO_RESOLUTION:-320x240}"
DATA="$ROOT/../shared/data/real"

"$ROOT/tools/setup.sh"
"$ROOT/tools/build.sh"
RIR="$BUILD/bin/rir"
EVAL_SFM="$(find "$BUILD" -name rir_eval_sfm -type f -perm -u+x | head -n 1)"
export RIR_PLUGIN_PATH="$BUILD/plugins"

echo
echo "== rir main job on the demo place ($RES) =="
echo "   (recognition at test time is not built yet; this is the training chain)"
mkdir -p "$OUT"
echo "-- 1/5 simulate the training scan"
"$RIR" sim demo --phase train --out "$OUT/train" --resolution "$RES" --overwrite

echo "-- 2/5 train: SfM, view selection, simulated annotation, association, propagation, place model"
"$RIR" run "$ROOT/graphs/train.yaml" --set input="$OUT/train" --set output="$OUT/train_result"
"$RIR" place info "$OUT/train_result"

echo "-- 3/5 SfM accuracy against the simulator's ground truth"
if [ -n "$EVAL_SFM" ]; then
  "$EVAL_SFM" "$OUT/train" "$OUT/train_result/sfm" | tee "$OUT/sfm_eval.json"
fi

echo "-- 4/5 the paper's NN pose and bg+fgwarp baselines on the test phase (ground-truth poses)"
"$RIR" sim demo --phase test --out "$OUT/test" --resolution "$RES" --overwrite
"$RIR" run "$ROOT/graphs/baselines.yaml" --set train="$OUT/train" \
  --set test="$OUT/test" --set output="$OUT/baselines"

echo "-- 5/5 propagation on the real APC shelf scene (2 annotated views)"
APC="$DATA/apc2016-shelf-scene0000/scene-0000"
if [ -d "$APC" ]; then
  "$RIR" run "$ROOT/graphs/eval_propagation.yaml" --set input="$APC" \
    --set annotated=0,5 --set output="$OUT/apc"
else
  echo "skipped: $APC not found"
fi

echo
echo "== recall / precision (paper §7 metric, percent) =="
printf "%-42s %s\n" "demo place, propagated train labels" "$(cat "$OUT/train_result/summary.txt")"
printf "%-42s %s\n" "demo test, NN pose (paper 63.95/68.56)" "$(cat "$OUT/baselines/nn_pose/summary.txt")"
printf "%-42s %s\n" "demo test, bg+fgwarp (paper 70.15/97.61)" "$(cat "$OUT/baselines/bg_fgwarp/summary.txt")"
if [ -f "$OUT/apc/summary.txt" ]; then
  printf "%-42s %s\n" "APC scene (real), 2 views labelled" "$(cat "$OUT/apc/summary.txt")"
fi
