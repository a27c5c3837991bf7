#!/bin/bash
# Installs every Debian 12 package that phongsplat's build, tests, benchmarks and data fetching need.
# Idempotent; run as root (or with sudo) on a fresh machine. Packages only, never downloads of source trees.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libglm-dev libepoxy-dev libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri libglfw3-dev
  libtbb-dev libnanoflann-dev libopenvdb-dev libboost-iostreams-dev zlib1g-dev libstb-dev
  nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev
  xvfb xauth time python3-matplotlib
  libopenmpi-dev openmpi-bin
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  echo "setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
# Node.js runs the LAZ decoder (tools/laz, laz-perf pinned by its package-lock.json). A machine whose
# node and npm came from elsewhere (e.g. NodeSource) keeps them: Debian's npm would conflict.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  echo "setup: installing nodejs npm" >&2
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null
fi
repo=$(cd "$(dirname "$0")/.." && pwd)
if [[ ! -d $repo/tools/laz/node_modules/laz-perf ]]; then
  echo "setup: npm ci in tools/laz (laz-perf, the LAZ decoder)" >&2
  (cd "$repo/tools/laz" && npm ci --silent --no-audit --no-fund)
fi
echo "setup: all ${#packages[@]} packages present" >&2
