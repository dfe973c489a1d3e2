#!/usr/bin/env bash
# Installs every Debian 12 package crowdsim needs, only those missing.
# Idempotent and silent when everything is already there.
set -euo pipefail

packages=(
  # toolchain
  cmake ninja-build g++ ccache pkg-config
  # simulation
  librecast-dev nlohmann-json3-dev
  # tests and benchmarks
  doctest-dev libbenchmark-dev libvalijson-dev
  # rendering, UI, LLM (later layers)
  libglfw3-dev libimgui-dev libglm-dev libtinygltf-dev libcurl4-openssl-dev
  libosmesa6-dev libstb-dev libcpp-httplib-dev khronos-api xvfb xauth fonts-dejavu-core
  libgl1-mesa-dri
  # headless video export (crowdsim run --video); GL loader regeneration test
  ffmpeg python3 zlib1g-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null | grep -qx installed; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "setup: installing ${missing[*]}"
sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
