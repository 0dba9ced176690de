#!/usr/bin/env bash
# Shared set-up for ./run.sh and ./test.sh: install the missing Debian 12 packages, then configure
# and build one build tree. Usage: scripts/setup.sh BUILD_DIR BUILD_TYPE [extra cmake args...]
# Safe to run again: apt-get runs only when a package is missing, the build is incremental.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
    build-essential cmake ninja-build pkg-config
    libimgui-dev libglfw3-dev libglm-dev libinsighttoolkit5-dev libtbb-dev libepoxy-dev
    nlohmann-json3-dev libcli11-dev libstb-dev libgtest-dev libbenchmark-dev
    xvfb xauth libgl1-mesa-dri libegl-mesa0 xdotool clang-format
    dpkg-dev file desktop-file-utils
)

missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
    echo "setup: installing ${#missing[@]} missing package(s): ${missing[*]}"
    sudo_cmd=()
    if [[ $(id -u) -ne 0 ]]; then
        command -v sudo >/dev/null || { echo "setup: need root or sudo to install packages" >&2; exit 1; }
        sudo_cmd=(sudo)
    fi
    export DEBIAN_FRONTEND=noninteractive
    "${sudo_cmd[@]}" apt-get update -q
    "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

build_dir=${1:-build}
build_type=${2:-Release}
shift 2 || true
werror=OFF
[[ ${CI:-} == true ]] && werror=ON
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="$build_type" -DFOCAL_WERROR="$werror" "$@" >/dev/null
cmake --build "$build_dir" --parallel "$(nproc)"
