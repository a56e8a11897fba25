#!/usr/bin/env bash
# The README's test command: installs what the build needs, builds, and runs
# every test (unit, plugin, whole-graph, CLI). Real-data tests read
# ../shared/data/real/ beside the checkout and skip (saying why) without it.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${RIR_BUILD_DIR:-$ROOT/build}"
"$ROOT/tools/setup.sh"
"$ROOT/tools/build.sh"
cd "$BUILD"
ctest --output-on-failure -j "${RIR_JOBS:-$(nproc)}" "$@"
