#!/usr/bin/env bash
# Benchmark of the annotation stage: a simulated place's training
# sequence through graphs/train_gt_poses.yaml (ground-truth poses) or
# graphs/train.yaml (SfM poses). Prints the number of selected views and
# their coverage, association merges and fragmentation, propagation recall
# and precision (the paper's §7 metric), wall time and peak RSS (GNU time).
#
#   tools/bench/annotation_kitchen.sh [SEQUENCE_DIR] [OUT_DIR]
#
# SEQUENCE_DIR is rendered with `rir sim PLACE --phase train` when it does
# not exist yet (a minute or two at 320x240), and reused otherwise. Env:
# RIR_BUILD_DIR (default ./build), RIR_ANNOT_PLACE (kitchen),
# RIR_ANNOT_RESOLUTION (320x240), RIR_ANNOT_GRAPH (train_gt_poses or train),
# RIR_ANNOT_STRIDE (3: every 3rd rig frame), RIR_ANNOT_SET (extra
# "--set k=v" words for rir run, e.g. "--set select.stop_at_coverage=1").
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD="${RIR_BUILD_DIR:-$ROOT/build}"
PLACE="${RIR_ANNOT_PLACE:-kitchen}"
RES="${RIR_ANNOT_RESOLUTION:-320x240}"
GRAPH="${RIR_ANNOT_GRAPH:-train_gt_poses}"
STRIDE="${RIR_ANNOT_STRIDE:-3}"
SEQ="${1:-$ROOT/out/bench/${PLACE}_${RES}}"
OUT="${2:-$ROOT/out/bench/${PLACE}_${RES}_${GRAPH}_s${STRIDE}}"
RIR="$BUILD/bin/rir"
export RIR_PLUGIN_PATH="${RIR_PLUGIN_PATH:-$BUILD/plugins}"
for f in "$RIR" /usr/bin/time; do
  [ -x "$f" ] || { echo "annotation_kitchen.sh: $f not found (build first)" >&2; exit 1; }
done
case "$GRAPH" in
  train|train_gt_poses) ;;
  *) echo "annotation_kitchen.sh: RIR_ANNOT_GRAPH must be train or train_gt_poses, got '$GRAPH'" >&2; exit 1 ;;
esac

if [ ! -f "$SEQ/frames.txt" ]; then
  echo "-- rendering $PLACE ($RES) into $SEQ"
  "$RIR" sim "$PLACE" --phase train --out "$SEQ" --resolution "$RES"
fi
mkdir -p "$(dirname "$OUT")"
LOG="$OUT.log"
echo "-- $GRAPH on $SEQ (stride $STRIDE) into $OUT"
# shellcheck disable=SC2086  # RIR_ANNOT_SET is a list of words on purpose
/usr/bin/time -v -o "$OUT.time" "$RIR" run "$ROOT/graphs/$GRAPH.yaml" \
  --set input="$SEQ" --set output="$OUT" --set stride="$STRIDE" \
  ${RIR_ANNOT_SET:-} > "$LOG" 2>&1 || { cat "$LOG" >&2; exit 1; }

python3 - "$OUT" <<'PY'
import json, re, sys
out = sys.argv[1]
t = open(out + ".time").read()
wall = t.split("Elapsed (wall clock) time (h:mm:ss or m:ss):")[1].split()[0]
secs = 0.0
for part in wall.split(":"):
    secs = secs * 60 + float(part)
rss_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", t).group(1))
sel = open(out + "/selection.yaml").read()
total = int(re.search(r"total_surface_voxels: (\d+)", sel).group(1))
covered = [int(c) for c in re.findall(r"covered_after: (\d+)", sel)]
report = json.load(open(out + "/run_report.json"))
node = {n["name"]: n for n in report["nodes"]}
m = json.load(open(out + "/label_metrics.json"))
ident = m["identity"]
print(f"selected views   {len(covered)} of {len(m['images'])} images")
print(f"coverage         {100.0 * covered[-1] / max(total, 1):.2f} % of {total} coverable voxels"
      f" (select {node['select']['total_s']:.1f} s)")
print(f"global ids       {ident['predicted_ids']} for {ident['truth_ids_matched']} GT objects,"
      f" {len(ident['fragmented_truth_ids'])} objects split, {len(ident['merges'])} merges"
      f" ({ident.get('merges_same_category', '?')} of one category: association's; the rest bleed)")
print(f"propagation      {m['summary']}")
print(f"wall time        {secs:.1f} s")
print(f"peak RSS         {rss_kb / 1024:.0f} MiB")
PY
