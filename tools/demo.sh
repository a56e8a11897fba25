#!/usr/bin/env bash
# The README's main job on the built-in demo place: install, build, simulate
# the training scan and the test revisit, train (SfM -> view selection ->
# simulated annotation -> association -> propagation -> place model), test
# (localisation, background subtraction, object recognition, conservative
# propagation, annotation requests), score the paper's two simplest
# baselines on the same frames, and print one table (tools/demo_table.js);
# the details stay in files under OUT.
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
mkdir -p "$OUT"
echo "-- 1/6 simulate the training scan"
"$RIR" sim demo --phase train --out "$OUT/train" --resolution "$RES" --overwrite

echo "-- 2/6 train: SfM, view selection, simulated annotation, association, propagation, place model"
"$RIR" run "$ROOT/graphs/train.yaml" --set input="$OUT/train" --set output="$OUT/train_result"
"$RIR" place info "$OUT/train_result"

echo "-- 3/6 SfM accuracy against the simulator's ground truth -> $OUT/sfm_eval.json"
if [ -n "$EVAL_SFM" ]; then
  "$EVAL_SFM" "$OUT/train" "$OUT/train_result/sfm" > "$OUT/sfm_eval.json"
fi

echo "-- 4/6 simulate the test revisit and test: localise, subtract the background, recognise, propagate, ask"
"$RIR" sim demo --phase test --out "$OUT/test" --resolution "$RES" --overwrite
"$RIR" run "$ROOT/graphs/test.yaml" --set place="$OUT/train_result" \
  --set input="$OUT/test" --set output="$OUT/test_result"

echo "-- 5/6 the paper's NN pose and bg+fgwarp baselines on the same frames (ground-truth poses)"
"$RIR" run "$ROOT/graphs/baselines.yaml" --set train="$OUT/train" \
  --set test="$OUT/test" --set output="$OUT/baselines"

echo "-- 6/6 propagation on the real APC shelf scene (2 annotated views)"
APC="$DATA/apc2016-shelf-scene0000/scene-0000"
if [ -d "$APC" ]; then
  "$RIR" run "$ROOT/graphs/eval_propagation.yaml" --set input="$APC" \
    --set annotated=0,5 --set output="$OUT/apc"
else
  echo "skipped: $APC not found"
fi

echo
echo "== the demo place (paper §7 metric, percent; details in $OUT) =="
node "$ROOT/tools/demo_table.js" "$OUT"
