#!/usr/bin/env bash
# Formats the tree's C++ with .clang-format (clang-format 16 or later); --check lists the files
# that do not follow it and exits 1 instead.
set -euo pipefail
cd "$(dirname "$0")/.."
formatter=""
for candidate in clang-format-19 clang-format-18 clang-format-17 clang-format-16 clang-format; do
  if command -v "$candidate" >/dev/null 2>&1; then
    major=$("$candidate" --version | sed -n 's/.*version \([0-9]*\).*/\1/p')
    if [ -n "$major" ] && [ "$major" -ge 16 ]; then formatter=$candidate; break; fi
  fi
done
if [ -z "$formatter" ]; then
  echo "format.sh: needs clang-format 16 or later (Debian 12: apt-get install clang-format-16)" >&2
  exit 2
fi
mapfile -t files < <(git ls-files '*.hpp' '*.cpp')
if [ "${1:-}" = "--check" ]; then
  bad=0
  for f in "${files[@]}"; do
    if ! "$formatter" --style=file "$f" | cmp -s - "$f"; then echo "not formatted: $f"; bad=1; fi
  done
  exit $bad
fi
"$formatter" --style=file -i "${files[@]}"
