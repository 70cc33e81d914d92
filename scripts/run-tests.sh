#!/usr/bin/env bash
# Quick start, command 2: set up, build and run all tests - the optimised build, then the
# AddressSanitizer + UndefinedBehaviorSanitizer build. Long scenario runs (label "long")
# are left out; run them with: ctest --test-dir build/release -L long
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup-debian.sh
./scripts/build.sh release
ctest --preset release -j "$(nproc)"
if [ "${TILTH_SKIP_SANITIZE:-0}" != 1 ]; then
  ./scripts/build.sh sanitize
  ctest --preset sanitize -j "$(nproc)"
fi
