#!/usr/bin/env bash
# Installs what flapsim's tests need on a fresh Debian machine: the Vulkan loader and Mesa's
# lavapipe (a Vulkan driver on the CPU that wgpu finds as a software adapter), Chromium (the
# headless browser tests/pages.rs renders the report pages in), and a Python virtual
# environment `.venv` (the independent data generator in tools/, the Python package).
set -euo pipefail
# Debian packages, as root or through sudo.
apt_install() {
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  DEBIAN_FRONTEND=noninteractive $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "$@" >/dev/null
}
if [ -e /usr/share/vulkan/icd.d/lvp_icd.x86_64.json ] || ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1; then
  echo "setup: lavapipe already installed"
else
  apt_install mesa-vulkan-drivers libvulkan1
  echo "setup: installed mesa-vulkan-drivers (lavapipe) and libvulkan1"
fi
if command -v chromium >/dev/null 2>&1; then
  echo "setup: chromium already installed"
else
  apt_install chromium
  echo "setup: installed chromium (headless, for tests/pages.rs)"
fi
# A Python virtual environment `.venv`: numpy for tools/tethered_rig.py, the independent
# generator of synthetic measurements the diagnosis is tested on (tests/independent_rig.rs); and
# for the Python package (python/, issue 22) maturin to build it, pytest to test it, pandas and
# matplotlib for its optional conversions and the example's plot, dask.distributed for the
# cluster recipe (examples/sweep_on_dask.py).
cd "$(dirname "$0")/.."
PYTHON_PACKAGES="numpy maturin pytest pandas matplotlib dask distributed"
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
if .venv/bin/python -c "import numpy, maturin, pytest, pandas, matplotlib, dask.distributed" >/dev/null 2>&1; then
  echo "setup: .venv with numpy, maturin, pytest, pandas, matplotlib and dask already there"
else
  .venv/bin/pip install --quiet --disable-pip-version-check $PYTHON_PACKAGES
  echo "setup: .venv with $PYTHON_PACKAGES"
fi
