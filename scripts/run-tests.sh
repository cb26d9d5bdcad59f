#!/usr/bin/env bash
# Installs pdm's dependencies, then builds and runs every test: the release
# preset (tests, the pdm tool and the benchmarks are compiled), then the
# sanitize preset (address + undefined). Exits non-zero on any failure.
# Usage (fresh Debian 12, as root or with sudo): bash scripts/run-tests.sh
set -euo pipefail
cd "$(dirname "$0")/.."
# ccache caches the tests' precompiled-header compiles only with this sloppiness.
export CCACHE_SLOPPINESS="${CCACHE_SLOPPINESS:-pch_defines,time_macros,include_file_mtime,include_file_ctime}"
jobs=$(nproc)
start=$SECONDS
step() { printf '\n== %s (%ds)\n' "$*" $((SECONDS - start)); }

step "install dependencies"
bash scripts/install-deps.sh

for preset in release sanitize; do
  step "configure $preset"
  cmake --preset "$preset"
  step "build $preset"
  cmake --build --preset "$preset" --parallel "$jobs"
  step "test $preset"
  ctest --preset "$preset" --parallel "$jobs"
done
step "all tests passed"
ccache --show-stats 2>/dev/null | grep -iE "hits|misses" | head -3 || true
