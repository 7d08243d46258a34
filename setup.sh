#!/usr/bin/env bash
# Sets up a fresh machine for s2g-bench, then runs the main job on the shipped defaults.
#   bash setup.sh            # install everything, then run the main job
#   bash setup.sh --no-run   # install only (what CI does before the tests)
# System packages: Mesa EGL/OSMesa for offscreen rendering, espeak-ng for the espeak-ng voices
# and, with mbrola and its voices (Debian contrib and non-free), for the far MBROLA voices.
set -euo pipefail
cd "$(dirname "$0")"
RUN_MAIN=1
[[ "${1:-}" == "--no-run" ]] && RUN_MAIN=0

APT_PACKAGES=(libegl1 libegl-mesa0 libgl1-mesa-dri libosmesa6 espeak-ng)
# MBROLA: the program is in contrib, the voices in non-free (non-commercial licences: the far
# evaluation voices only, never trained on; see docs/speech.md).
APT_PACKAGES+=(mbrola mbrola-us2 mbrola-us3 mbrola-en1)
missing=()
for pkg in "${APT_PACKAGES[@]}"; do
  dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
done
if (( ${#missing[@]} )); then
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  SOURCES=/etc/apt/sources.list.d/debian.sources  # deb822: add contrib non-free to main's line
  if [[ -f $SOURCES ]] && ! grep -q "^Components:.*non-free" "$SOURCES"; then
    $SUDO sed -i -E 's/^Components: main$/Components: main contrib non-free/' "$SOURCES"
  elif [[ ! -f $SOURCES && -f /etc/apt/sources.list ]] && ! grep -q " non-free" /etc/apt/sources.list; then
    $SUDO sed -i -E 's/^(deb .* main)$/\1 contrib non-free/' /etc/apt/sources.list
  fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
fi

PYTHON=${PYTHON:-python3}
[[ -x .venv/bin/python ]] || "$PYTHON" -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
# torch first and pinned: the CPU wheel on this machine's disk (a looser pin pulls CUDA builds).
.venv/bin/python -m pip install -q "torch==2.13.0"
.venv/bin/python -m pip install -q -e ".[dev]"

if (( RUN_MAIN )); then
  export MUJOCO_GL=${MUJOCO_GL:-egl}
  .venv/bin/s2g-bench main
fi
