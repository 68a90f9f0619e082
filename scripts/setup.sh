#!/usr/bin/env bash
# Installs the Debian 12 packages csqmi needs. Idempotent: returns quickly when all are present.
set -euo pipefail
PKGS=(build-essential cmake pkg-config libpcl-dev libfcl-dev libompl-dev libeigen3-dev libboost-all-dev
      catch2 liboctomap-dev octomap-tools libopenmpi-dev nlohmann-json3-dev libpng-dev zlib1g-dev
      python3 python3-matplotlib libomp-14-dev clang-14 libclang-rt-14-dev clang-tidy-14
      pybind11-dev python3-pybind11 python3-dev python3-numpy python3-pytest python3-mypy)
missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PKGS[@]} packages present"
  exit 0
fi
echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y --no-install-recommends "${missing[@]}"
