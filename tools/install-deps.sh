#!/usr/bin/env bash
# Installs every Debian package alvinn needs to build, test and run.
# Idempotent: when everything is present it only checks (no apt-get update, a second or two).
# Usage: tools/install-deps.sh [--bench]   (--bench adds the peers used by tools/bench only;
# clang and libFuzzer are for the test suite's short fuzz runs and tools/fuzz.sh)
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev
  libosmesa6-dev libglu1-mesa-dev
  libassimp-dev assimp-testmodels
  libopencv-dev ffmpeg
  libavcodec-dev libavformat-dev libavutil-dev libswscale-dev libx264-164
  libhdf5-dev
  sumo sumo-tools
  libcli11-dev nlohmann-json3-dev libtomlplusplus-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev qemu-user clang libfuzzer-14-dev
  python3 python3-h5py python3-numpy python3-matplotlib python3-onnx gnuplot-nox
  python3-dev pybind11-dev python3-pytest
  chromium
  libopenmpi-dev openmpi-bin
)
for option in "$@"; do
  case "$option" in
    --bench) packages+=(libopenblas-dev libdnnl-dev libtorch-dev) ;;
    *) echo "install-deps: unknown option '$option' (use --bench)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
