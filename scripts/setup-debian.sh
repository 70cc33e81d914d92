#!/usr/bin/env bash
# Installs the Debian 12 packages tilth needs, if any are missing (apt-get, as root). Packages
# named as arguments are wanted too (run-tests.sh --tsan: clang and its OpenMP runtime).
set -euo pipefail
packages=(cmake g++ make libeigen3-dev libboost-dev doctest-dev libcli11-dev nlohmann-json3-dev gnuplot-nox "$@")
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "tilth: missing Debian packages: ${missing[*]}" >&2
  echo "tilth: run as root, or: sudo apt-get install ${missing[*]}" >&2
  exit 1
fi
echo "tilth: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
