#!/usr/bin/env bash
# Installs pdm's dependencies, then builds and runs every test with the release
# preset (tests, the pdm tool and the benchmarks are compiled); with
# `--sanitize`, again under the sanitize preset (address + undefined).
# Exits non-zero on any failure.
# Usage (fresh Debian 12, as root or with sudo): bash scripts/run-tests.sh
set -euo pipefail
cd "$(dirname "$0")/.."
# ccache caches the tests' precompiled-header compiles only with this sloppiness.
# Paths below the checkout are hashed relative to it, so a clone elsewhere
# reuses the cache (CI clones afresh into another folder).
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"
export CCACHE_SLOPPINESS="${CCACHE_SLOPPINESS:-pch_defines,time_macros,include_file_mtime,include_file_ctime}"
jobs=$(nproc)
start=$SECONDS
step() { printf '\n== %s (%ds)\n' "$*" $((SECONDS - start)); }

step "install dependencies"
bash scripts/install-deps.sh

# The release preset always; `--sanitize` adds the address+undefined preset
# (same tests; it doubles the build time, so CI runs it only when asked).
presets=(release)
[ "${1:-}" = "--sanitize" ] && presets+=(sanitize)
for preset in "${presets[@]}"; do
  step "configure $preset"
  cmake --preset "$preset"
  step "build $preset"
  cmake --build --preset "$preset" --parallel "$jobs"
  step "test $preset"
  ctest --preset "$preset" --parallel "$jobs"
done
step "all tests passed"
ccache --show-stats 2>/dev/null | grep -iE "hits|misses" | head -3 || true
