#!/usr/bin/env bash
# Quick start, command 1: set up, build, and run the main job with its defaults: the straw
# bond calibration (tilth-calibrate-straw, report in straw-calibration/report.html). Extra
# arguments are passed to it (e.g. --fidelity quick, --jobs 4, --out DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup-debian.sh
./scripts/build.sh release tilth-calibrate-straw  # the main job only: the tests and other programs are run-tests.sh's
exec ./build/release/examples/tilth-calibrate-straw "$@"
