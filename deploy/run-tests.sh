#!/usr/bin/env bash
# Installs, builds, and runs every test (ctest: labels unit, papers, integration, faults).
# Extra arguments go to ctest (e.g. -L unit).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/build.sh
cd build
exec ctest --output-on-failure --timeout 900 -j2 "$@"
