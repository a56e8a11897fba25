#!/usr/bin/env bash
# Side-by-side benchmark: Open3D's frame-to-frame
# RGB-D odometry and its pose-graph pipeline against our hand-held SfM graph
# (graphs/sfm_handheld.yaml) on the same 7-Scenes frames, in one run, plus
# our graph on the SUN3D fragment. Every trajectory is scored by
# rir_eval_sfm (ATE RMSE after SE(3) Umeyama alignment, TUM definition), so
# all rows use the same metric and the same ground truth.
#
# Needs: a build with bin/rir, the sources and sfm plugins and rir_eval_sfm;
# Debian python3-open3d (0.16) and python3-numpy, run by /usr/bin/python3
# (apt-get install -y python3-open3d). This is a benchmark, not a test: CI
# does not install Open3D and does not run it.
#
#   tools/bench/open3d_vs_rir.sh [BUILD_DIR [OUT_DIR]]
#
# BUILD_DIR defaults to $RIR_BUILD_DIR or ./build, OUT_DIR to a fresh
# temporary folder (kept: every trajectory and report stays there). Data
# comes from $RIR_DATA_DIR (default ../shared/data/real beside the repo).
# Times are wall-clock seconds of each whole method (reading the frames
# included) and the CPU seconds it used; the machine's other load is printed
# with them, since a shared two-core machine makes wall time noisy.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD="$(cd "${1:-${RIR_BUILD_DIR:-$ROOT/build}}" && pwd)"
OUT="${2:-$(mktemp -d /tmp/open3d_vs_rir.XXXXXX)}"
DATA="${RIR_DATA_DIR:-$ROOT/../shared/data/real}"
SEVEN="$DATA/7scenes-redkitchen-a"
SUN3D="$DATA/sun3d-office-3dmatch/fragment-1"
PY=/usr/bin/python3

RIR="$BUILD/bin/rir"
EVAL_SFM="$(find "$BUILD" -name rir_eval_sfm -type f -perm -u+x | head -n 1)"
export RIR_PLUGIN_PATH="$BUILD/plugins"
die() { echo "open3d_vs_rir.sh: $*" >&2; exit 1; }
[[ -x "$RIR" ]] || die "$RIR not found: build the rir target first"
[[ -n "$EVAL_SFM" ]] || die "rir_eval_sfm not found under $BUILD"
[[ -d "$SEVEN" ]] || die "$SEVEN: no such folder (set RIR_DATA_DIR)"
[[ -d "$SUN3D" ]] || die "$SUN3D: no such folder (set RIR_DATA_DIR)"
"$PY" -c "import open3d" 2>/dev/null ||
  die "$PY cannot import open3d: apt-get install -y python3-open3d"
mkdir -p "$OUT"

# The binaries come from BUILD's source tree, which need not be this one.
src="$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$BUILD/CMakeCache.txt")"
if commit="$(git -C "$src" rev-parse --short HEAD 2>/dev/null)"; then
  git -C "$src" diff --quiet HEAD -- engine plugins graphs || commit+="+local"
else
  commit="unknown ($src is not a git checkout)"
fi
echo "rir built from $src, commit $commit; graph from $ROOT/graphs"
echo "Open3D $("$PY" -c 'import open3d; print(open3d.__version__)')"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg); results in $OUT"

# times.tsv: method dataset_folder result_dir wall_s cpu_s
: > "$OUT/times.tsv"

# Open3D: the helper times itself (after importing Open3D) and prints JSON.
"$PY" "$ROOT/tools/bench/open3d_odometry.py" "$SEVEN" "$OUT" |
  while read -r line; do
    echo "$line" | "$PY" -c '
import json, sys
j = json.loads(sys.stdin.read())
print("\t".join([j["method"], sys.argv[1], sys.argv[2] + "/" + j["method"],
                 str(j["wall_s"]), str(j["cpu_s"])]))' "$SEVEN" "$OUT" \
      >> "$OUT/times.tsv"
  done

# Open3D works in the depth camera's frame (it reads the folder's 585 px
# depth intrinsics), while our reader serves raw Kinect v1 folders as the
# colour camera, depth registered to it, and moves the ground truth there
# (engine/vision/io/reader_frame_folder.cc: 2.5 cm along the depth camera's x).
# Move Open3D's poses the same way, so all rows are scored against the same
# ground truth: world_from_color = world_from_depth * depth_from_color.
to_color_camera() {  # trajectory.txt (TUM), rewritten in place
  "$PY" - "$1" <<'EOF'
import os, sys
path = sys.argv[1]
os.replace(path, path + ".depth_camera")
out = []
for line in open(path + ".depth_camera"):
    f = line.split()
    if len(f) != 8 or line.startswith("#"):
        out.append(line)
        continue
    tx, ty, tz, qx, qy, qz, qw = (float(x) for x in f[1:8])
    # First column of the rotation matrix times 0.025 m (R * (0.025, 0, 0)).
    c0 = (1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy + qz * qw),
          2 * (qx * qz - qy * qw))
    tx, ty, tz = tx + 0.025 * c0[0], ty + 0.025 * c0[1], tz + 0.025 * c0[2]
    out.append(f"{f[0]} {tx:.9f} {ty:.9f} {tz:.9f} " + " ".join(f[4:8]) +
               "\n")
with open(path + ".tmp", "w") as g:
    g.writelines(out)
os.replace(path + ".tmp", path)
EOF
}
if grep -qE '^[[:space:]]*(5\.850*e\+0*2|585(\.0*)?)[[:space:]]' \
  "$SEVEN/camera-intrinsics.txt"; then
  for method in open3d_odometry open3d_posegraph; do
    if [[ -f "$OUT/$method/trajectory.txt" ]]; then
      to_color_camera "$OUT/$method/trajectory.txt"
    fi
  done
fi

# Ours: `rir run` of the hand-held graph, timed as a whole process.
run_rir() {  # name dataset
  local name="$1" dataset="$2" result="$OUT/$1"
  local t0 t1 cpu
  t0="$(date +%s.%N)"
  /usr/bin/time -f "%U %S" -o "$OUT/$name.cpu" "$RIR" run \
    "$ROOT/graphs/sfm_handheld.yaml" --set "input=$dataset" \
    --set "output=$result" > "$OUT/$name.log" 2>&1 ||
    die "rir run failed on $dataset, see $OUT/$name.log"
  t1="$(date +%s.%N)"
  cpu="$(awk '{print $1 + $2}' "$OUT/$name.cpu")"
  printf '%s\t%s\t%s\t%.3f\t%.3f\n' "$name" "$dataset" "$result" \
    "$(echo "$t1 - $t0" | bc)" "$cpu" >> "$OUT/times.tsv"
}
run_rir rir_handheld "$SEVEN"
run_rir rir_handheld_sun3d "$SUN3D"
echo "load after:  $(cut -d' ' -f1-3 /proc/loadavg)"

# Score every result with the same tool, then print the table.
echo
printf '%-22s %-22s %7s %10s %9s %9s %8s\n' method data placed \
  "ATE (cm)" "wall (s)" "CPU (s)" "s/frame"
while IFS=$'\t' read -r method dataset result wall cpu; do
  "$EVAL_SFM" "$dataset" "$result" > "$result/eval.json" ||
    die "rir_eval_sfm failed on $result"
  "$PY" - "$result/eval.json" "$method" "$dataset" "$wall" "$cpu" <<'EOF'
import json, os, sys
path, method, dataset, wall, cpu = sys.argv[1:]
j = json.load(open(path))
name = os.path.basename(dataset.rstrip("/"))
if name.startswith("fragment"):
    name = os.path.basename(os.path.dirname(dataset.rstrip("/")))
print(f"{method:<22} {name[:22]:<22} {j['placed_frames']:>3}/{j['frames']:<3} "
      f"{100 * j['ate_rmse_m']:>10.3f} {float(wall):>9.1f} {float(cpu):>9.1f} "
      f"{float(wall) / j['frames']:>8.3f}")
EOF
done < "$OUT/times.tsv"
