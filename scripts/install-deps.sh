#!/usr/bin/env bash
# Installs every Debian package rpk's build, tests, demo and benchmarks need. Idempotent: when all
# packages are already present it does nothing (no apt-get update, no network).
# Usage: scripts/install-deps.sh            (everything)
set -euo pipefail

packages=(
  # toolchain and build
  build-essential cmake pkg-config ccache
  # core libraries
  libeigen3-dev libnanoflann-dev libtbb-dev zlib1g-dev libpng-dev
  # CLI and formats
  libcli11-dev nlohmann-json3-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # simulation: ray casting and physics
  libembree-dev libbullet-dev
  # plots and renders
  libcairo2-dev
  # browser viewer tests
  chromium nodejs npm
  # benchmark peers (and oracle scripts) run side by side with rpk
  libpcl-dev python3-open3d python3-numpy python3-scipy python3-matplotlib libopencv-contrib-dev python3-opencv
)

# npm packages of the browser viewer (three.js, embedded into rpk at build time; playwright-core for the
# headless-Chromium viewer test), pinned by web/package-lock.json. Idempotent: npm ci runs
# only when node_modules is missing or older than the lock file. node_modules is never committed.
install_npm_packages() {
  local dir
  dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/web"
  if [ ! -f "$dir/node_modules/.package-lock.json" ] || [ "$dir/package-lock.json" -nt "$dir/node_modules/.package-lock.json" ]; then
    echo "install-deps: npm ci --prefix web"
    npm ci --prefix "$dir" --no-audit --no-fund --loglevel=error
  else
    echo "install-deps: npm packages of web/ present"
  fi
}

missing=()
for p in "${packages[@]}"; do
  # nodejs builds that bundle npm (e.g. NodeSource's) conflict with Debian's npm package: npm on PATH is enough.
  if [ "$p" = npm ] && command -v npm >/dev/null 2>&1; then continue; fi
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  install_npm_packages
  exit 0
fi

echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
install_npm_packages
