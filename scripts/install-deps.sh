#!/usr/bin/env bash
# Installs the Debian packages invjac needs, only those missing.
# Idempotent: when everything is present it returns at once.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libopencv-dev libeigen3-dev libceres-dev libgtest-dev libgmock-dev
  libcli11-dev nlohmann-json3-dev libbenchmark-dev
  # the Python package and its tests (for /usr/bin/python3)
  pybind11-dev python3-pybind11 python3-numpy python3-pytest
  # pip install --no-build-isolation . into a venv, python3 -m build --no-isolation --wheel
  python3-venv python3-pip python3-setuptools python3-wheel python3-build
  # --select / --show tests under a virtual display: synthetic input, screenshots
  xvfb xdotool python3-pil
  # ViSP's real footage (mire-2, cube, video/cube.mpeg) for the real-video sweep (75 MB download)
  visp-images-data
)
# Extra packages for optional steps (e.g. ffmpeg-less video writing is handled by OpenCV).
packages+=("$@")

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present" >&2
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=()
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    SUDO=(sudo)
  else
    echo "install-deps: error: need root (or sudo) to install: ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
if ! "${SUDO[@]}" apt-get install -y --no-install-recommends "${missing[@]}" >/tmp/invjac-apt.log 2>&1; then
  # The package lists may be stale or absent on a fresh image: refresh once and retry.
  if ! { "${SUDO[@]}" apt-get update >>/tmp/invjac-apt.log 2>&1 &&
         "${SUDO[@]}" apt-get install -y --no-install-recommends "${missing[@]}" >>/tmp/invjac-apt.log 2>&1; }; then
    echo "install-deps: error: apt-get could not install: ${missing[*]}" >&2
    echo "install-deps: see /tmp/invjac-apt.log; last lines:" >&2
    tail -n 15 /tmp/invjac-apt.log >&2
    exit 1
  fi
fi
echo "install-deps: done" >&2
