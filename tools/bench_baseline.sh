#!/usr/bin/env bash
# Times a Google Benchmark target of this checkout against the same target
# built from an earlier commit, so that a speed-up is measured against the
# code it replaces instead of a copy of that code kept in the library.
#
#   tools/bench_baseline.sh REV BENCH_TARGET [benchmark args...]
#   tools/bench_baseline.sh ca6d5c4 geometry_bench --benchmark_filter=Warp
#
# REV is checked out with `git worktree` into $RIR_BASELINE_ROOT/src-<sha>
# and built (that one target and what it links) into
# $RIR_BASELINE_ROOT/build-<sha>; both are reused by later calls. The current
# build ($RIR_BUILD_DIR) builds the target too. Then the two binaries run in
# turn, $RIR_BENCH_ROUNDS rounds of --benchmark_repetitions=$RIR_BENCH_REPS
# each, so that load on a shared machine hits both alike, and the script
# prints, per benchmark, the median CPU and wall time of each build and the
# ratio current / baseline (< 1: the current code is faster). A benchmark
# that exists in one build only gets "-" in the other.
#
# The baseline binary reads the current checkout's data: RIR_DATA_DIR
# defaults to ../shared/data/real beside it (the baseline worktree has no
# data folder beside it).
#
# Env: RIR_BUILD_DIR (default ./build), RIR_BASELINE_ROOT (default
# ./build-baseline), RIR_BENCH_ROUNDS (5), RIR_BENCH_REPS (1), RIR_JOBS (2),
# RIR_BENCH_OUT (folder for the JSON outputs; default a temporary one).
# ccache is used when installed (CCACHE_DIR as set by the caller).
set -euo pipefail

die() { echo "bench_baseline.sh: $*" >&2; exit 1; }
[ $# -ge 2 ] || die "usage: tools/bench_baseline.sh REV BENCH_TARGET [benchmark args...]"
REV_ARG="$1"
TARGET="$2"
shift 2

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
CURRENT_BUILD="${RIR_BUILD_DIR:-$ROOT/build}"
BASE_ROOT="${RIR_BASELINE_ROOT:-$ROOT/build-baseline}"
ROUNDS="${RIR_BENCH_ROUNDS:-5}"
REPS="${RIR_BENCH_REPS:-1}"
JOBS="${RIR_JOBS:-2}"
export RIR_DATA_DIR="${RIR_DATA_DIR:-$(cd "$ROOT/.." && pwd)/shared/data/real}"

REV="$(git -C "$ROOT" rev-parse --verify --quiet "$REV_ARG^{commit}")" ||
  die "$REV_ARG: not a commit of $ROOT"
SHORT="${REV:0:12}"
SRC="$BASE_ROOT/src-$SHORT"
BASE_BUILD="$BASE_ROOT/build-$SHORT"

LAUNCHER=()
if command -v ccache >/dev/null 2>&1; then
  LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi

# The baseline sources: a detached worktree at REV (made once).
mkdir -p "$BASE_ROOT"
if [ ! -e "$SRC/.git" ]; then
  git -C "$ROOT" worktree add --detach "$SRC" "$REV" >/dev/null ||
    die "git worktree add $SRC $REV failed"
fi
[ "$(git -C "$SRC" rev-parse HEAD)" = "$REV" ] ||
  die "$SRC is not at $REV (remove it with: git worktree remove $SRC)"

# Configures BUILD from SRC if needed and builds TARGET; logs beside BUILD.
build_target() {
  local src="$1" build="$2" log="$2.log"
  if [ ! -f "$build/build.ninja" ]; then
    cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DRIR_BUILD_BENCHMARKS=ON "${LAUNCHER[@]}" >"$log" 2>&1 ||
      { cat "$log" >&2; die "configuring $build failed"; }
  fi
  cmake --build "$build" --target "$TARGET" -j "$JOBS" >>"$log" 2>&1 ||
    { tail -n 40 "$log" >&2; die "building $TARGET in $build failed ($log)"; }
}
# The benchmark binary of BUILD, by name (its folder may differ between
# revisions).
find_binary() {
  local exe
  exe="$(find "$1" -name "$TARGET" -type f -perm -u+x -not -path '*/CMakeFiles/*' | head -n 1)"
  [ -n "$exe" ] || die "no executable $TARGET under $1"
  echo "$exe"
}

echo "building $TARGET at $SHORT (baseline) in $BASE_BUILD" >&2
build_target "$SRC" "$BASE_BUILD"
if [ -f "$CURRENT_BUILD/build.ninja" ]; then
  echo "building $TARGET in $CURRENT_BUILD (current)" >&2
  cmake --build "$CURRENT_BUILD" --target "$TARGET" -j "$JOBS" >/dev/null ||
    die "building $TARGET in $CURRENT_BUILD failed"
else
  die "$CURRENT_BUILD is not a configured build (tools/build.sh first)"
fi
BASE_EXE="$(find_binary "$BASE_BUILD")"
CURRENT_EXE="$(find_binary "$CURRENT_BUILD")"

OUT="${RIR_BENCH_OUT:-$(mktemp -d "${TMPDIR:-/tmp}/rir_bench_baseline.XXXXXX")}"
mkdir -p "$OUT"
for ((round = 1; round <= ROUNDS; ++round)); do
  for side in baseline current; do
    exe="$BASE_EXE"
    [ "$side" = current ] && exe="$CURRENT_EXE"
    echo "round $round/$ROUNDS: $side" >&2
    "$exe" "$@" --benchmark_repetitions="$REPS" \
      --benchmark_out="$OUT/$side.$round.json" --benchmark_out_format=json \
      >/dev/null || die "$exe failed (round $round)"
  done
done

DESCRIBE="$(git -C "$ROOT" describe --always --dirty)"
/usr/bin/env python3 - "$OUT" "$ROUNDS" "$SHORT" "$DESCRIBE" <<'EOF'
import glob, json, statistics, sys

out, rounds, base_rev, current_rev = sys.argv[1:5]
times = {}  # name -> side -> ([cpu], [real]), in the benchmark's unit
units, order = {}, []
for side in ("baseline", "current"):
    for path in sorted(glob.glob(f"{out}/{side}.*.json")):
        with open(path) as f:
            report = json.load(f)
        for b in report["benchmarks"]:
            if b.get("run_type", "iteration") != "iteration":
                continue
            if b.get("error_occurred"):
                continue
            name = b.get("run_name", b["name"])
            if name not in times:
                order.append(name)
                times[name] = {"baseline": ([], []), "current": ([], [])}
            units[name] = b.get("time_unit", "ns")
            times[name][side][0].append(b["cpu_time"])
            times[name][side][1].append(b["real_time"])

def med(xs):
    return statistics.median(xs) if xs else None

def fmt(x):
    return "-" if x is None else f"{x:.4g}"

def ratio(a, b):
    return "-" if a is None or b is None or b == 0 else f"{a / b:.3f}"

print(f"baseline {base_rev}, current {current_rev}; medians of {rounds} "
      "interleaved rounds")
print()
print("| benchmark | unit | CPU baseline | CPU current | CPU current/baseline "
      "| wall baseline | wall current | wall current/baseline | runs |")
print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
for name in order:
    t = times[name]
    cb, cc = med(t["baseline"][0]), med(t["current"][0])
    rb, rc = med(t["baseline"][1]), med(t["current"][1])
    runs = f'{len(t["baseline"][0])}/{len(t["current"][0])}'
    print(f"| {name} | {units[name]} | {fmt(cb)} | {fmt(cc)} | {ratio(cc, cb)} "
          f"| {fmt(rb)} | {fmt(rc)} | {ratio(rc, rb)} | {runs} |")
EOF
echo "JSON outputs: $OUT" >&2
