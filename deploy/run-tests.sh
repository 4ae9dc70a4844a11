#!/usr/bin/env bash
# Installs, builds, and runs every test (ctest: labels unit, papers, integration, faults).
# Extra arguments go to ctest (e.g. -L unit).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/build.sh
# Fast DDS's shared-memory transport leaves its ports and segments behind in /dev/shm when a
# process dies without closing them (a crash, SIGKILL); a participant that later opens the same
# port can wait on it forever. Earlier runs on this machine may have left such zombies: remove
# them (only those no live process holds) before the tests start.
fastdds shm clean > /dev/null 2>&1 || echo "run-tests: fastdds shm clean failed; stale shared memory may stall a test" >&2
cd build
exec ctest --output-on-failure --timeout 900 -j2 "$@"
