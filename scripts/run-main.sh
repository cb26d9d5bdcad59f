#!/usr/bin/env bash
# Installs pdm's dependencies, builds the pdm tool (release preset) and runs
# the main job: stippling the bundled 256x256 greyscale image
# (data/sphere-256.pgm, a shaded sphere made by data/make-sphere-pgm.py) with
# 10,000 dots by optimal transport (blue-noise sampling, thesis Algorithm 1),
# written to out/stipple.svg and out/stipple.png.
# Usage (fresh Debian 12, as root or with sudo): bash scripts/run-main.sh
set -euo pipefail
cd "$(dirname "$0")/.."
# Same ccache settings as scripts/run-tests.sh, so both share the cache.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"
export CCACHE_SLOPPINESS="${CCACHE_SLOPPINESS:-pch_defines,time_macros,include_file_mtime,include_file_ctime}"
bash scripts/install-deps.sh
cmake --preset release
cmake --build --preset release --target pdm_tool --parallel "$(nproc)"
mkdir -p out
build/release/examples/pdm stipple data/sphere-256.pgm -n 10000 --seed 1 -o out/stipple.svg --png out/stipple.png
echo "wrote $PWD/out/stipple.svg and $PWD/out/stipple.png"
