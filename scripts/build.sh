#!/usr/bin/env bash
# Configures and builds twip in ./build (Release with debug info), with Ninja and ccache when
# they are installed (scripts/setup.sh installs Ninja).
set -euo pipefail
cd "$(dirname "$0")/.."
args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo)
if [ ! -f build/CMakeCache.txt ] && command -v ninja >/dev/null; then args+=(-G Ninja); fi
command -v ccache >/dev/null && args+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B build "${args[@]}" >/dev/null
cmake --build build -j"$(nproc)"
