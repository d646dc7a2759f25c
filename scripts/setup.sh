#!/usr/bin/env bash
# Installs the Debian 12 packages TouchAffect needs, only those that are missing.
# Idempotent and fast when everything is present (one dpkg query). Usage: scripts/setup.sh [--bench]
set -euo pipefail

packages=(
  g++ cmake ninja-build pkg-config make
  libeigen3-dev libhdf5-dev zlib1g-dev libpng-dev libgif-dev
  libimgui-dev libstb-dev libglfw3-dev libegl-dev libegl-mesa0 libgl1-mesa-dri libgl-dev libopengl-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev
  fonts-dejavu-core xvfb xauth
  chromium  # the HTML report's test opens it in a real headless browser
)
if [[ "${1:-}" == "--bench" ]]; then
  packages+=(python3-sklearn python3-pandas r-cran-ranger r-cran-jsonlite time)
fi
if [[ "${1:-}" == "--fuzz" ]]; then
  packages+=(clang libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "setup: installing ${missing[*]}" >&2
sudo=()
if [[ $(id -u) -ne 0 ]]; then sudo=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
