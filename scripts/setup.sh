#!/usr/bin/env bash
# Installs the Debian 12 packages screwflow needs (only those missing), then configures and builds
# into build/. Run as root on a fresh machine; safe to run again (a second run only rebuilds).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake pkg-config libeigen3-dev coinor-libipopt-dev libnlopt-cxx-dev
          libsundials-dev catch2 libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libfmt-dev
          gnuplot-nox)
missing=()
for p in "${packages[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSCREWFLOW_WERROR="$werror" >/dev/null
cmake --build build -j"$(nproc)" >&2
