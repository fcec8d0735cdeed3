#!/usr/bin/env bash
# Installs what flapsim's tests need on a fresh Debian machine: the Vulkan loader and Mesa's
# lavapipe (a Vulkan driver on the CPU that wgpu finds as a software adapter), and a Python
# virtual environment `.venv` with numpy (for the independent data generator in tools/).
set -euo pipefail
if [ -e /usr/share/vulkan/icd.d/lvp_icd.x86_64.json ] || ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1; then
  echo "setup: lavapipe already installed"
else
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq mesa-vulkan-drivers libvulkan1 >/dev/null
  echo "setup: installed mesa-vulkan-drivers (lavapipe) and libvulkan1"
fi
# A Python virtual environment with numpy for tools/tethered_rig.py, the independent generator
# of synthetic measurements the diagnosis is tested on (tests/independent_rig.rs).
cd "$(dirname "$0")/.."
if .venv/bin/python -c "import numpy" >/dev/null 2>&1; then
  echo "setup: .venv with numpy already there"
else
  python3 -m venv .venv
  .venv/bin/pip install --quiet --disable-pip-version-check numpy
  echo "setup: created .venv with numpy"
fi
