#!/usr/bin/env bash
# Runs every harness of a fuzz build for a bounded time over its committed
# seed corpus (fuzz/corpus/<harness>/, read-only) and a working corpus in the
# build folder (new inputs go there). Exits non-zero at the first crash,
# leak, timeout or out-of-memory; the input is saved as
# BUILD/fuzz-artifacts/<harness>-crash-<sha1> (README.md: reproduce it).
#
#   fuzz/run.sh BUILD [SECONDS_EACH] [HARNESS...]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="$(cd "${1:?usage: fuzz/run.sh BUILD [SECONDS_EACH] [HARNESS...]}" && pwd)"
SECONDS_EACH="${2:-30}"
shift $(( $# >= 2 ? 2 : $# ))
HARNESSES=("$@")
if [ ${#HARNESSES[@]} -eq 0 ]; then
  HARNESSES=(graph labelme place rig frames trajectory)
fi
mkdir -p "$BUILD/fuzz-artifacts"
for h in "${HARNESSES[@]}"; do
  work="$BUILD/fuzz-corpus/$h"
  mkdir -p "$work"
  echo "fuzz: $h for ${SECONDS_EACH} s"
  # -timeout: one input taking longer is a hang; -rss_limit_mb bounds memory
  # (2 GB: the CI machine runs other jobs).
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "$BUILD/fuzz/fuzz_$h" -max_total_time="$SECONDS_EACH" -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$BUILD/fuzz-artifacts/$h-" \
    "$work" "$ROOT/fuzz/corpus/$h" 2>"$BUILD/fuzz-$h.log" \
    || { tail -n 60 "$BUILD/fuzz-$h.log"; echo "fuzz: $h FAILED"; exit 1; }
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$BUILD/fuzz-$h.log" \
    | sed "s/^/fuzz: $h /"
done
