#!/usr/bin/env bash
# Installs pdm's dependencies, builds the pdm tool (release preset) and runs
# the main job: the power diagram of the bundled 300 weighted sites
# (data/sites-2d.txt), drawn to out/diagram.svg and out/diagram.png, with a
# statistics summary on stdout.
# Usage (fresh Debian 12, as root or with sudo): bash scripts/run-main.sh
set -euo pipefail
cd "$(dirname "$0")/.."
# ccache caches the tests' precompiled-header compiles only with this sloppiness.
export CCACHE_SLOPPINESS="${CCACHE_SLOPPINESS:-pch_defines,time_macros,include_file_mtime,include_file_ctime}"
bash scripts/install-deps.sh
cmake --preset release
cmake --build --preset release --target pdm_tool --parallel "$(nproc)"
mkdir -p out
build/release/examples/pdm diagram --domain box:0,1,0,1 data/sites-2d.txt -o out/diagram.svg -o out/diagram.png
