#!/usr/bin/env bash
# Quick start, command 1: set up, build, and run the main job with its defaults
# (for now tilth-settle, the settling demo; extra arguments are passed to it).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup-debian.sh
./scripts/build.sh release
exec ./build/release/examples/tilth-settle "$@"
