#!/usr/bin/env bash
# The demo: installs, builds, and flies the default mission in real time through every process:
# flight-sim, flight-mocap, flight-estimator, flightd with the pid_cascade plugin, flight-motors
# driving flight-sim's simulated DroneCAN ESCs (over the loopback UDP bus: this kernel may have
# no CAN), and flight-recorder. Prints the per-phase figures and writes build/demo/summary.json,
# build/demo/flight.svg and the recording build/demo/flight.mcap.
# Extra arguments go to flight-sitl (e.g. --lockstep, --mission FILE, --controller NAME); with
# --lockstep the rotors are commanded directly (a CAN command carries no lockstep step).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/build.sh
mkdir -p build/demo
can=(--can "udp:$((40000 + $$ % 20000))")
for a in "$@"; do [ "$a" = --lockstep ] && can=(); done
exec build/bin/flight-sitl --run-dir build/demo --json build/demo/summary.json --plot build/demo/flight.svg \
  --record build/demo/flight.mcap "${can[@]}" "$@"
