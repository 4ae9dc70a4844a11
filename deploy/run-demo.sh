#!/usr/bin/env bash
# The demo: installs, builds, and flies the default mission in real time through every process
# (flight-sim, flight-mocap, flight-estimator, flightd with the pid_cascade plugin), then prints
# the per-phase figures and writes build/demo/summary.json and build/demo/flight.svg.
# Extra arguments go to flight-sitl (e.g. --lockstep, --mission FILE, --controller NAME).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/build.sh
mkdir -p build/demo
exec build/bin/flight-sitl --run-dir build/demo --json build/demo/summary.json --plot build/demo/flight.svg "$@"
