#!/usr/bin/env bash
# Installs every Debian 12 package crowdsim needs, only those missing, then the npm packages of
# tools/llm-engine (the test inference engine) when they are missing or older than their lockfile.
# Idempotent and silent when everything is already there.
set -euo pipefail

packages=(
  # toolchain
  cmake ninja-build g++ ccache pkg-config
  # simulation
  librecast-dev nlohmann-json3-dev
  # tests
  doctest-dev libvalijson-dev
  # rendering, UI, LLM (later layers)
  libglfw3-dev libimgui-dev libglm-dev libtinygltf-dev libcurl4-openssl-dev libssl-dev
  libosmesa6-dev libstb-dev libcpp-httplib-dev xvfb xauth fonts-dejavu-core
  libgl1-mesa-dri
  # the GL loader, generated at build time by glad 2 from the Khronos registry it ships
  python3-glad
  # headless video export (crowdsim run --video); PNG compression
  ffmpeg zlib1g-dev
  # crowdsim report's figures (tools/report/crowd_report.py); the report test renders the
  # page in a headless browser
  python3-matplotlib chromium
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null | grep -qx installed; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -ne 0 ]; then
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
fi

# tools/llm-engine: the test inference engine (node-llama-cpp, pinned in its package-lock.json).
# Installed from the npm registry only; its prebuilt CPU binary comes in @node-llama-cpp/linux-x64,
# so nothing is downloaded or built by its install script (skipped) nor at run time.
engine="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/llm-engine"
node_version="none"
node_major=0
if command -v node >/dev/null; then
  node_version="$(node --version 2>/dev/null || echo unknown)"
  node_major="${node_version#v}"
  node_major="${node_major%%.*}"
  [[ "$node_major" =~ ^[0-9]+$ ]] || node_major=0
fi
if [ "$node_major" -lt 20 ]; then
  echo "setup: tools/llm-engine needs Node.js >= 20 (found $node_version): Debian 12's nodejs 18 will not do; install Node.js 20" >&2
  exit 1
fi
stamp="$engine/node_modules/.package-lock.json" # written by npm at the end of each install
if [ ! -f "$stamp" ] || [ ! -d "$engine/node_modules/@node-llama-cpp/linux-x64" ] \
   || [ "$engine/package-lock.json" -nt "$stamp" ] || [ "$engine/package.json" -nt "$stamp" ]; then
  command -v npm >/dev/null || { echo "setup: tools/llm-engine needs npm (it comes with Node.js 20)" >&2; exit 1; }
  echo "setup: installing node-llama-cpp 3.21.1"
  npm_log="$(mktemp)"
  # --omit=optional: node-llama-cpp lists every platform's binary (CUDA, Vulkan: ~650 MB) as
  # optional; the CPU one we use is a direct dependency. --ignore-scripts and
  # NODE_LLAMA_CPP_SKIP_DOWNLOAD: its postinstall must never try to download or build llama.cpp.
  if ! (cd "$engine" && NODE_LLAMA_CPP_SKIP_DOWNLOAD=true npm ci --no-audit --no-fund --omit=optional \
          --ignore-scripts --loglevel=error >"$npm_log" 2>&1); then
    cat "$npm_log" >&2
    rm -f "$npm_log"
    echo "setup: npm ci in tools/llm-engine failed" >&2
    exit 1
  fi
  rm -f "$npm_log"
  touch "$stamp"
fi
