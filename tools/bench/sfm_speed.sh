#!/usr/bin/env bash
# End-to-end speed of the panoramic SfM (goal: the kitchen's 1,680
# images at 640x480 in <= 180 s, >= 10 images/s) with a baseline measured in
# the same run: each repetition runs tools/bench/sfm_kitchen.sh once with the
# baseline build and once with the build under test, alternating, and
# records the load average before each run. Prints every run (wall,
# images/s, peak RSS, base ATE, load), the medians per build and the ratio
# of the medians. On a shared machine only the ratio means much.
#
#   tools/bench/sfm_speed.sh [SEQUENCE_DIR] [OUT_ROOT]
#
# Env: RIR_BUILD_DIR (build under test, default ./build), RIR_BASE_BUILD_DIR
# (baseline build; unset = no baseline), RIR_SPEED_RUNS (repetitions,
# default 1), RIR_SPEED_NEW_SET (extra "--set k=v" words for the build under
# test only, e.g. a param the baseline does not have), and sfm_kitchen.sh's
# RIR_SFM_* variables. A build dir needs
# bin/rir, plugins/ and tools/sfm/rir_eval_sfm; a lib/ folder in it is put
# on LD_LIBRARY_PATH (for a copied build).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
SEQ="${1:-$ROOT/out/bench/kitchen_640x480}"
OUT_ROOT="${2:-$ROOT/out/bench/sfm_speed}"
RUNS="${RIR_SPEED_RUNS:-1}"
BUILDS=()
LABELS=()
if [ -n "${RIR_BASE_BUILD_DIR:-}" ]; then
  BUILDS+=("$RIR_BASE_BUILD_DIR")
  LABELS+=(baseline)
fi
BUILDS+=("${RIR_BUILD_DIR:-$ROOT/build}")
LABELS+=(new)
mkdir -p "$OUT_ROOT"
TABLE="$OUT_ROOT/runs.tsv"
printf 'build\trun\twall_s\timages_per_s\tpeak_rss_mib\tate_cm\tload1_before\n' \
  > "$TABLE"

for run in $(seq 1 "$RUNS"); do
  for i in "${!BUILDS[@]}"; do
    build="${BUILDS[$i]}"
    label="${LABELS[$i]}"
    out="$OUT_ROOT/${label}_$run"
    load=$(cut -d' ' -f1 /proc/loadavg)
    echo "-- $label run $run (load $load): $build" >&2
    log="$out.log"
    mkdir -p "$out"
    (
      export RIR_BUILD_DIR="$build" RIR_PLUGIN_PATH="$build/plugins"
      [ -d "$build/lib" ] && export LD_LIBRARY_PATH="$build/lib"
      [ "$label" = new ] &&
        export RIR_SFM_SET="${RIR_SFM_SET:-} ${RIR_SPEED_NEW_SET:-}"
      "$ROOT/tools/bench/sfm_kitchen.sh" "$SEQ" "$out"
    ) > "$log"
    field() { grep "^$1" "$log" | awk '{print $'"$2"'}'; }
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$label" "$run" \
      "$(field 'wall time' 3)" "$(field throughput 2)" \
      "$(field 'peak RSS' 3)" "$(field 'ATE base' 3)" "$load" >> "$TABLE"
    cat "$log"
  done
done

python3 - "$TABLE" <<'EOF'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
print("\nbuild     run  wall s  images/s  peak MiB  ATE cm  load before")
for r in rows:
    print(f"{r['build']:9} {r['run']:>3} {float(r['wall_s']):7.1f} "
          f"{float(r['images_per_s']):9.2f} {float(r['peak_rss_mib']):9.0f} "
          f"{float(r['ate_cm']):7.2f}  {r['load1_before']}")
med = {}
for b in dict.fromkeys(r["build"] for r in rows):
    sel = [r for r in rows if r["build"] == b]
    med[b] = {k: statistics.median(float(r[k]) for r in sel)
              for k in ("wall_s", "images_per_s", "peak_rss_mib", "ate_cm")}
    m = med[b]
    print(f"median {b:9} wall {m['wall_s']:.1f} s, {m['images_per_s']:.2f} images/s,"
          f" peak {m['peak_rss_mib']:.0f} MiB, ATE {m['ate_cm']:.2f} cm"
          f" ({len(sel)} runs)")
if "baseline" in med:
    b, n = med["baseline"], med["new"]
    print(f"ratio new/baseline: wall {n['wall_s'] / b['wall_s']:.2f}x,"
          f" peak RSS {n['peak_rss_mib'] / b['peak_rss_mib']:.2f}x")
EOF
