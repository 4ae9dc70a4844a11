#!/usr/bin/env bash
# Installs the dependencies (Debian 12 packages only) and builds flightd into ./build.
# Usage: deploy/build.sh [extra cmake args]. Idempotent: a second run only rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build build --parallel "$(nproc)"
