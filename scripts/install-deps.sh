#!/usr/bin/env bash
# Installs pdm's build and test dependencies from Debian 12 packages. Idempotent.
set -euo pipefail
pkgs=(build-essential cmake ninja-build ccache git pkg-config
      libcgal-dev libgmp-dev libmpfr-dev libeigen3-dev libceres-dev libboost-dev libtbb-dev
      libsuitesparse-dev libgtest-dev libgmock-dev libbenchmark-dev voro++-dev
      libstb-dev libcairo2-dev libcli11-dev libcgal-demo
      nlohmann-json3-dev libmuparser-dev coinor-libipopt-dev libexpat1-dev
      libopenblas0-serial)  # BLAS of CHOLMOD's supernodal Cholesky (Debian's alternatives prefer
                            # it to ATLAS): 1.25x faster; serial, as threaded BLAS fights TBB
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then echo "install-deps: all ${#pkgs[@]} packages present"; exit 0; fi
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
