#!/usr/bin/env bash
# Lockstep flight speed: simulated seconds per wall second for the four-process loop at 500 Hz
# (flight-sim -> flight-mocap -> flight-estimator -> flightd -> flight-sim, every hop over Fast DDS).
# Runs the default mission RUNS times (default 3) and prints each run and the median.
# Usage: bench/sitl_speed.sh BUILD_DIR [RUNS]
set -euo pipefail
build=${1:?usage: sitl_speed.sh BUILD_DIR [RUNS]}
runs=${2:-3}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
printf '%-5s %10s %10s %10s %15s\n' run sim_s wall_s sim/wall "wall per step"
for i in $(seq 1 "$runs"); do
  # flight-sitl prints: "51.3 s simulated in 10.8 s wall: 4.75x real time"
  "$build/bin/flight-sitl" --lockstep --quiet --seed "$i" --run-dir "$out/run$i" | grep "simulated in" |
    awk -v run="$i" '{sim=$1; wall=$5; printf "%-5s %10.1f %10.1f %9.2fx %12.0f us\n", run, sim, wall, sim/wall, wall/(sim*500)*1e6}'
done | tee "$out/table"
awk '{print $4}' "$out/table" | tr -d x | sort -g |
  awk '{a[NR]=$1} END {m=(NR%2)?a[(NR+1)/2]:(a[NR/2]+a[NR/2+1])/2; printf "median: %.2fx real time (500 Hz loop, 4 processes, 4 DDS hops per step)\n", m}'
