#!/usr/bin/env bash
# Installs every Debian 12 package the project needs. Idempotent and non-interactive:
# packages already present are skipped, so a second run costs a few seconds.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git
  libeigen3-dev coinor-libipopt-dev libbullet-dev
  libosmesa6-dev libstb-dev ffmpeg fonts-dejavu-core
  libnanoflann-dev liblbfgspp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libspdlog-dev
  python3 python3-matplotlib python3-numpy python3-yaml file
  ros-core-dev libnav-msgs-dev libsensor-msgs-dev libstd-msgs-dev
  slurm-wlm munge
  clang-format clang-tidy clang libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ "${#missing[@]}" -gt 0 ]; then
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $sudo_cmd apt-get update -qq
  $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#packages[@]} packages present"
fi
