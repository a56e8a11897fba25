#!/usr/bin/env bash
# Panoramic SfM on the tea area rendered on the fly (goal: the whole
# tea area, 21,407 rig frames = 85,628 images at 640x480, must complete with
# peak RSS <= 8 GB; the time is reported). Runs graphs/train_sfm_sim.yaml
# (sim/RenderPlace -> sfm/Keypoints -> sfm/PanoramicSfm; no images on disk:
# the place would be ~61 GB) under GNU time, then rir_eval_sfm on the truth
# folder the graph writes.
#
#   tools/bench/sfm_tea.sh [FRAMES|all] [OUT]
#   nohup tools/bench/sfm_tea.sh all /tmp/tea_full > /tmp/tea_full.log 2>&1 &
#
# FRAMES: the first FRAMES rig frames of the training scan (default 250;
# 0 or "all" = the whole place). OUT (default out/bench/tea_area_FRAMES_sim)
# receives everything: the SfM result and truth/, run.log (rir run's stdout:
# the per-node timing table), time.txt (GNU time -v), rss.log ("epoch_s
# rss_kib" every 10 s), progress.log (every 10 s: elapsed, RSS, CPU seconds,
# load average and the engine's progress line "done/total ticks, rate, ETA";
# after the last tick the SfM collector runs: its stage, e.g. "sfm: pose
# graph and loop gate (at 1h02m)", or "sfm: collector running" before any),
# eval.json (rir_eval_sfm --pairs) and summary.txt (what is printed at the
# end). `rir run` draws its progress line only when stdout is a terminal, so
# the run is started under script(1), which gives it a pseudo-terminal.
#
# Env: RIR_BUILD_DIR (default ./build), RIR_BIN (rir binary, default
# $RIR_BUILD_DIR/bin/rir), RIR_EVAL_SFM (default
# $RIR_BUILD_DIR/tools/sfm/rir_eval_sfm), RIR_PLUGIN_PATH (default
# $RIR_BUILD_DIR/plugins), RIR_SFM_SET (extra --set words, e.g.
# "threads=2 sfm.rig_check=false"), RIR_RUN_THREADS (engine threads, 2).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD="${RIR_BUILD_DIR:-$ROOT/build}"
ARG="${1:-250}"
case "$ARG" in
  all | 0) FRAMES=0 ;;
  *[!0-9]* | '') echo "sfm_tea.sh: FRAMES must be a number or 'all', got '$ARG'" >&2; exit 2 ;;
  *) FRAMES="$ARG" ;;
esac
NAME=$([ "$FRAMES" = 0 ] && echo all || echo "$FRAMES")
OUT="${2:-$ROOT/out/bench/tea_area_${NAME}_sim}"
RIR="${RIR_BIN:-$BUILD/bin/rir}"
EVAL="${RIR_EVAL_SFM:-$BUILD/tools/sfm/rir_eval_sfm}"
export RIR_PLUGIN_PATH="${RIR_PLUGIN_PATH:-$BUILD/plugins}"
for exe in "$RIR" "$EVAL"; do
  [ -x "$exe" ] || { echo "sfm_tea.sh: $exe not found (build first)" >&2; exit 1; }
done
command -v script > /dev/null || { echo "sfm_tea.sh: needs script(1) (util-linux)" >&2; exit 1; }
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
rm -f "$OUT/pid" "$OUT/progress.raw"
: > "$OUT/rss.log"
: > "$OUT/progress.log"

sets=(--set place=tea_area --set resolution=640x480 --set max_frames="$FRAMES"
      --set output="$OUT")
# shellcheck disable=SC2206  # RIR_SFM_SET is a list of words on purpose
for kv in ${RIR_SFM_SET:-}; do sets+=(--set "$kv"); done
cmd=(/usr/bin/time -v -o "$OUT/time.txt" "$RIR" run "$ROOT/graphs/train_sfm_sim.yaml"
     --threads "${RIR_RUN_THREADS:-2}" "${sets[@]}")
printf -v quoted '%q ' "${cmd[@]}"
load_start=$(cut -d' ' -f1-3 /proc/loadavg)
echo "-- train_sfm_sim on tea_area, max_frames=$FRAMES, load $load_start" | tee "$OUT/summary.txt"
echo "   $quoted" >> "$OUT/summary.txt"
# stdout (a pty: the timing table) -> run.log; stderr (progress line) ->
# progress.raw. `exec` makes the shell's pid GNU time's; rir is its child.
SHELL=/bin/bash script -qfec "echo \$\$ > '$OUT/pid'; exec $quoted 2> '$OUT/progress.raw'" \
  /dev/null < /dev/null > "$OUT/run.log" 2>&1 &
runner=$!
start=$(date +%s)
rir_pid=""
while kill -0 "$runner" 2> /dev/null; do
  if [ -z "$rir_pid" ] && [ -s "$OUT/pid" ]; then
    rir_pid=$(pgrep -P "$(cat "$OUT/pid")" | head -1 || true)
  fi
  if [ -n "$rir_pid" ] && [ -r "/proc/$rir_pid/status" ]; then
    now=$(date +%s)
    rss=$(awk '/VmRSS/ {print $2}' "/proc/$rir_pid/status" 2> /dev/null || echo 0)
    [ -n "$rss" ] && echo "$now $rss" >> "$OUT/rss.log"
    # utime + stime of the process (fields 14, 15 in clock ticks).
    cpu=$(awk -v hz="$(getconf CLK_TCK)" '{printf "%.0f", ($14 + $15) / hz}' \
      "/proc/$rir_pid/stat" 2> /dev/null || echo "?")
    line=$(tr '\r' '\n' < "$OUT/progress.raw" 2> /dev/null | grep -a 'ticks' | tail -1 |
      sed 's/  */ /g' || true)
    phase="$line"
    # The line reads "done/total ticks ..." and is redrawn at most 4 times a
    # second, so the last draw may stop a tick short; it stays up while the
    # collector runs. Streams are over when done == total, or done is within
    # 1 % of total and the line did not change for 20 s.
    if [[ "$line" =~ ^\ ?([0-9]+)/([0-9]+)\ ticks ]]; then
      done_ticks=${BASH_REMATCH[1]} total_ticks=${BASH_REMATCH[2]}
      if [ "$line" = "${prev_line:-}" ]; then same=$((${same:-0} + 1)); else same=0; fi
      prev_line="$line"
      # After the ticks, the line shows the collector's latest status
      # (NodeContext::SetStatus): "... | sfm: pose graph (at 1h02m)".
      status=""
      [[ "$line" == *" | "* ]] && status="${line#* | }"
      if [ "$done_ticks" = "$total_ticks" ] ||
        { [ "$same" -ge 2 ] && [ $((done_ticks * 100)) -ge $((total_ticks * 99)) ]; }; then
        phase="streams done (last draw: ${line%% | *}); ${status:-sfm: collector running}"
      fi
    fi
    printf '%s elapsed %ds rss %d MiB cpu %ss load %s | %s\n' \
      "$(date -u +%H:%M:%S)" $((now - start)) $((${rss:-0} / 1024)) "$cpu" \
      "$(cut -d' ' -f1 /proc/loadavg)" "${phase:-starting}" >> "$OUT/progress.log"
  fi
  sleep 10
done
if ! wait "$runner"; then
  echo "sfm_tea.sh: rir run failed; see $OUT/run.log, $OUT/progress.raw" >&2
  tail -20 "$OUT/run.log" "$OUT/progress.raw" >&2 || true
  exit 1
fi
tr -d '\r' < "$OUT/run.log" > "$OUT/run.log.tmp" && mv "$OUT/run.log.tmp" "$OUT/run.log"
# A failed evaluation (e.g. a slice that never leaves its first stop: "ATE
# alignment is undetermined") still leaves the other figures.
"$EVAL" --pairs "$OUT/truth" "$OUT" > "$OUT/eval.json" 2> "$OUT/eval.err" ||
  echo "   rir_eval_sfm failed: $(cat "$OUT/eval.err")" | tee -a "$OUT/summary.txt"
echo "   load at the end $(cut -d' ' -f1-3 /proc/loadavg)" >> "$OUT/summary.txt"

python3 - "$OUT" "$FRAMES" <<'EOF' | tee -a "$OUT/summary.txt"
import json, re, sys
out, limit = sys.argv[1], int(sys.argv[2])
t = open(out + "/time.txt").read()
rss_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", t).group(1))
wall = t.split("Elapsed (wall clock) time (h:mm:ss or m:ss):")[1].split()[0]
secs = 0.0
for part in wall.split(":"):
    secs = secs * 60 + float(part)
user = float(re.search(r"User time \(seconds\): ([\d.]+)", t).group(1))
system = float(re.search(r"System time \(seconds\): ([\d.]+)", t).group(1))
run = json.load(open(out + "/run_report.json"))
try:
    ev = json.load(open(out + "/eval.json"))
except ValueError:
    ev = {"placed_frames": "?", "frames": "?"}
frames = run["ticks"]
images = 4 * frames
print(f"frames           {frames} rig frames = {images} images (640x480)")
print(f"wall time        {secs:.1f} s ({images / secs:.2f} images/s), "
      f"CPU {user:.0f} s user + {system:.0f} s system")
print(f"peak RSS         {rss_kb / 1024:.0f} MiB ({rss_kb / images:.0f} KiB per image)")
print(f"placed           {ev['placed_frames']} / {ev['frames']}")
cm = lambda key: (f"{100 * ev[key]:.2f} cm" if key in ev else "n/a")
base = cm("ate_rmse_m") if "ate_rmse_m" in ev else f"n/a ({ev.get('ate_error', '')})"
print(f"ATE RMSE         camera 0 {cm('ate_camera0_rmse_m')} (max "
      f"{cm('ate_camera0_max_m')}), base {base}")
if "pairs" in ev:
    print(f"pairs            {ev['pairs'].get('false_kept', '?')} false pairs kept")
print("per node (engine run report; total_s = sum of call durations):")
render = 0.0
for n in run["nodes"]:
    kp = n["counters"].get("keypoints")
    extra = f", {kp / images:.0f} keypoints/image" if kp else ""
    print(f"  {n['name']:12s} {n['type']:22s} calls {n['calls']:6d}  "
          f"total {n['total_s']:9.1f} s  median {1e3 * n['median_s']:8.1f} ms{extra}")
    if n["type"] == "sim/RenderPlace":
        render = n["total_s"]
stream = sum(n["total_s"] for n in run["nodes"]
             if n["type"] in ("sim/RenderPlace", "sfm/Keypoints"))
sfm = sum(n["total_s"] for n in run["nodes"] if n["type"] == "sfm/PanoramicSfm")
# Node times are wall time per call summed; render and keypoints overlap,
# so the share is of the summed node time, not of the run's wall time.
print(f"renderer share   {100 * render / (stream + sfm):.0f} % of the summed node "
      f"time of render + keypoints + sfm ({render:.0f} of {stream + sfm:.0f} s)")
try:
    stages = json.load(open(out + "/report.json")).get("time_s", {})
    print("sfm stages       " + ", ".join(f"{k} {v:.1f} s" for k, v in stages.items()))
except (OSError, ValueError):
    pass
# The collector's statuses (NodeContext::SetStatus): when each stage began,
# in seconds since the run started, and how long it lasted.
for n in run["nodes"]:
    status = n.get("status", [])
    if not status:
        continue
    print(f"stages of {n['name']} (start, duration; the run ended at {run['wall_s']:.0f} s):")
    for i, e in enumerate(status):
        end = status[i + 1]["at_s"] if i + 1 < len(status) else run["wall_s"]
        print(f"  {e['at_s']:8.0f} s {end - e['at_s']:8.1f} s  {e['text']}")
# The fixed part of the memory (libraries, the place's scene and textures)
# is the RSS when the first tick is done, read from progress.log.
fixed_mib = None
for row in open(out + "/progress.log"):
    m = re.search(r"rss (\d+) MiB .*\| (\d+)/\d+ ticks", row)
    if m and int(m.group(2)) > 0:
        fixed_mib = int(m.group(1))
        break
full = 21407
if limit != 0 and frames < full:
    k = full / frames
    peak_mib = rss_kb / 1024
    line = (f"LINEAR PROJECTION to {full} frames (x{k:.1f}; a projection, not a "
            f"measurement): wall ~{secs * k / 3600:.1f} h at this load (an "
            f"underestimate if any stage is super-linear, e.g. loop scoring); "
            f"peak RSS ~{peak_mib * k / 1024:.1f} GiB scaling all of it")
    if fixed_mib is not None and fixed_mib < peak_mib:
        line += (f", ~{(fixed_mib + (peak_mib - fixed_mib) * k) / 1024:.1f} GiB "
                 f"scaling only what came after the first tick ({fixed_mib} MiB)")
    print(line)
EOF
