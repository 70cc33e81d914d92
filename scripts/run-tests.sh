#!/usr/bin/env bash
# Quick start, command 2: set up, build and run all tests in the optimised build (about 7 min
# on 2 cores). Long scenario runs (label "long") are left out; run them with:
#   ctest --test-dir build/release -L long
# With --sanitize (or TILTH_SANITIZE=1) the library tests run again under AddressSanitizer +
# UndefinedBehaviorSanitizer (the "sanitize" preset: about 12 min more on 2 cores, most of it
# compiling).
set -euo pipefail
cd "$(dirname "$0")/.."
sanitize="${TILTH_SANITIZE:-0}"
for arg in "$@"; do
  case "$arg" in
    --sanitize) sanitize=1 ;;
    *) echo "run-tests.sh: unknown option '$arg' (valid: --sanitize)" >&2; exit 2 ;;
  esac
done
./scripts/setup-debian.sh
./scripts/build.sh release
ctest --preset release -j "$(nproc)"
if [ "$sanitize" = 1 ]; then
  ./scripts/build.sh sanitize
  ctest --preset sanitize -j "$(nproc)"
fi
