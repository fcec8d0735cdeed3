#!/usr/bin/env bash
# Installs what flapsim's tests need on a fresh Debian machine: the Vulkan loader and Mesa's
# lavapipe (a Vulkan driver on the CPU that wgpu finds as a software adapter).
set -euo pipefail
if [ -e /usr/share/vulkan/icd.d/lvp_icd.x86_64.json ] || ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1; then
  echo "setup: lavapipe already installed"
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq mesa-vulkan-drivers libvulkan1 >/dev/null
echo "setup: installed mesa-vulkan-drivers (lavapipe) and libvulkan1"
