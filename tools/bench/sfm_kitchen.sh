#!/usr/bin/env bash
# Speed benchmark of the panoramic SfM: the simulated kitchen's
# training sequence (432 rig frames x 4 cameras at 640x480, noise on)
# through graphs/train_sfm.yaml, end to end (read, SIFT, pairs, loops, BA,
# write). Prints wall time, images/s, peak RSS (GNU time -v) and the
# accuracy against the simulator's ground truth (rir_eval_sfm).
#
#   tools/bench/sfm_kitchen.sh [SEQUENCE_DIR] [OUT_DIR]
#
# SEQUENCE_DIR is rendered with `rir sim kitchen --phase train` when it does
# not exist yet (a few minutes), and reused otherwise. Env: RIR_BUILD_DIR
# (default ./build), RIR_SFM_PLACE (kitchen), RIR_SFM_RESOLUTION (640x480),
# RIR_SFM_SET (extra "--set k=v" words for rir run, e.g.
# "--set sfm.planar=false"), RIR_SFM_THREADS (2).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD="${RIR_BUILD_DIR:-$ROOT/build}"
PLACE="${RIR_SFM_PLACE:-kitchen}"
RES="${RIR_SFM_RESOLUTION:-640x480}"
SEQ="${1:-$ROOT/out/bench/${PLACE}_${RES}}"
OUT="${2:-$ROOT/out/bench/${PLACE}_${RES}_sfm}"
THREADS="${RIR_SFM_THREADS:-2}"
RIR="$BUILD/bin/rir"
# Found by name: a baseline build of another commit may place it elsewhere.
EVAL="$(find "$BUILD" -name rir_eval_sfm -type f -perm -u+x | head -n 1)"
EVAL="${EVAL:-$BUILD/tools/sfm/rir_eval_sfm}"
export RIR_PLUGIN_PATH="${RIR_PLUGIN_PATH:-$BUILD/plugins}"
for f in "$RIR" "$EVAL" /usr/bin/time; do
  [ -x "$f" ] || { echo "sfm_kitchen.sh: $f not found (build first)" >&2; exit 1; }
done

if [ ! -f "$SEQ/frames.txt" ]; then
  echo "-- rendering $PLACE ($RES) into $SEQ"
  "$RIR" sim "$PLACE" --phase train --out "$SEQ" --resolution "$RES"
fi
FRAMES=$(grep -vc '^#' "$SEQ/frames.txt")
CAMERAS=$(ls -d "$SEQ"/cam* | wc -l)
IMAGES=$((FRAMES * CAMERAS))

mkdir -p "$OUT"
echo "-- train_sfm on $SEQ ($FRAMES rig frames, $IMAGES images, $THREADS threads)"
# shellcheck disable=SC2086  # RIR_SFM_SET is a list of words on purpose
/usr/bin/time -v -o "$OUT/time.txt" "$RIR" run "$ROOT/graphs/train_sfm.yaml" \
  --threads "$THREADS" --set input="$SEQ" --set output="$OUT" \
  ${RIR_SFM_SET:-} > "$OUT/run.log" 2>&1 || { cat "$OUT/run.log" >&2; exit 1; }
"$EVAL" "$SEQ" "$OUT" > "$OUT/eval.json"

python3 - "$OUT" "$IMAGES" <<'EOF'
import json, re, sys
out, images = sys.argv[1], int(sys.argv[2])
t = open(out + "/time.txt").read()
wall = t.split("Elapsed (wall clock) time (h:mm:ss or m:ss):")[1].split()[0]
secs = 0.0
for part in wall.split(":"):
    secs = secs * 60 + float(part)
rss_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", t).group(1))
e = json.load(open(out + "/eval.json"))
r = json.load(open(out + "/report.json"))
p = r["pairs"]
print(f"wall time        {secs:.1f} s")
print(f"throughput       {images / secs:.2f} images/s ({images} images)")
print(f"peak RSS         {rss_kb / 1024:.0f} MiB")
print(f"placed frames    {e['placed_frames']} / {e['frames']}")
print(f"sequential pairs {p['consecutive_accepted']} / {p['consecutive_tried']} accepted"
      f" ({p['consecutive_accepted_cross_camera']} cross-camera)")
print(f"loop pairs       {p['loop_accepted']} / {p['loop_tried']} accepted")
print(f"ATE base         {e['ate_rmse_m'] * 100:.2f} cm (max {e['ate_max_m'] * 100:.2f})")
if "ate_camera0_rmse_m" in e:
    print(f"ATE camera 0     {e['ate_camera0_rmse_m'] * 100:.2f} cm (gauge-free)")
for c, n in zip(e.get("extrinsics_calibrated", []), e.get("extrinsics_nominal", [])):
    print(f"extrinsics {c['camera']}  {c['relative_to_cam0_rotation_deg']:.3f} deg"
          f" {c['relative_to_cam0_translation_mm']:.1f} mm relative to cam0"
          f" (nominal {n['relative_to_cam0_rotation_deg']:.3f} deg"
          f" {n['relative_to_cam0_translation_mm']:.1f} mm)")
print("stage times      " + ", ".join(f"{k} {v:.1f} s" for k, v in r["time_s"].items()))
EOF
