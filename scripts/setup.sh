#!/usr/bin/env bash
# Installs every Debian 12 package sphmix needs to build, test, benchmark and plot.
# Idempotent: packages already present are skipped, and apt-get update runs only when
# something is missing. Safe to re-run. Needs root or sudo.
set -euo pipefail

packages=(
  build-essential cmake ninja-build g++ clang-14 libomp-14-dev libclang-rt-14-dev
  clang-format clang-format-16 clang-tidy
  libeigen3-dev catch2 libbenchmark-dev libnanoflann-dev
  libtomlplusplus-dev libcli11-dev libfmt-dev
  gnuplot-nox python3
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "setup: done"
