#!/usr/bin/env bash
# Configures and builds one CMake preset (default: release) with all cores; the targets named
# after the preset, or everything.
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"
shift || true
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --preset "$preset" > "build-$preset.log" 2>&1 || { cat "build-$preset.log" >&2; exit 1; }
cmake --build --preset "$preset" -j "$(nproc)" "${targets[@]}"
rm -f "build-$preset.log"
