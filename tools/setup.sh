#!/usr/bin/env bash
# Installs the Debian packages the build needs (idempotent: does nothing when
# they are all present). Run as root or with sudo available.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libyaml-cpp-dev libboost-dev libboost-filesystem-dev
  libeigen3-dev libopencv-dev libceres-dev liboctomap-dev
  nlohmann-json3-dev libcpp-httplib-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libssl-dev  # SHA-256 of the run cache (engine/runtime/run_cache.h)
  # The parsers' libFuzzer harnesses (fuzz/): clang and its runtimes
  # (libFuzzer, ASan, UBSan), which clang only recommends.
  clang libclang-rt-14-dev
  # The BLAS under CHOLMOD (Ceres' sparse Cholesky: pose graph, bundle
  # adjustment). Without it apt resolves libblas.so.3 to ATLAS' generic
  # build; Debian's alternatives prefer OpenBLAS once it is installed
  # (plugins/sfm/pose_graph/pose_graph_bench.cc measures the difference).
  libopenblas0-pthread
  chromium nodejs  # annotator browser test (tests/annotator), the main job's table (tools/demo_table.js); npm comes with nodejs or Debian's npm
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
else
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# npm (the annotator's browser test runs `npm ci`): NodeSource's nodejs
# bundles it, Debian's nodejs does not and needs Debian's npm package.
if ! command -v npm >/dev/null 2>&1; then
  echo "setup: installing npm"
  $SUDO apt-get install -y -q --no-install-recommends npm
fi
