#!/usr/bin/env bash
# CTest entry of the annotator's browser test (annotator_e2e.mjs).
#   run_browser_test.sh RIR_BIN MAKE_SEQUENCE_BIN WORK_DIR SCREENSHOT_PNG
# Exits 77 (CTest: skipped) with the reason when node or Chromium is not
# installed; installs playwright-core from package-lock.json (npm ci) when
# node_modules is missing.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ $# -ne 4 ]; then
  echo "usage: $0 RIR_BIN MAKE_SEQUENCE_BIN WORK_DIR SCREENSHOT_PNG" >&2
  exit 2
fi
if ! command -v node >/dev/null 2>&1; then
  echo "SKIP: node is not installed (apt-get install nodejs npm)"
  exit 77
fi
if [ ! -x /usr/bin/chromium ]; then
  echo "SKIP: /usr/bin/chromium is not installed (apt-get install chromium; tools/setup.sh lists it)"
  exit 77
fi
if [ ! -d "$HERE/node_modules/playwright-core" ]; then
  echo "installing playwright-core (npm ci) into $HERE/node_modules"
  (cd "$HERE" && npm ci --no-audit --no-fund)
fi
exec node "$HERE/annotator_e2e.mjs" --rir "$1" --make-seq "$2" --work "$3" --shot "$4"
