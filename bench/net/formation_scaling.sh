#!/usr/bin/env bash
# Experiment 5: what a simulated vehicle costs. 1, 3, 6 and 10 vehicles in one lockstep run
# (flight-sitl --vehicles N: one flight-sim world, and per vehicle flight-mocap, flight-estimator,
# flightd and a flight-ground stream or relay), each taking off and hovering for the same
# simulated time. Prints, per N, the CPU seconds of all the processes (getrusage of the children,
# from the summary), per vehicle and per simulated second, and how fast simulated time went
# against the wall clock.
# Usage: formation_scaling.sh BUILD_DIR [SIM_SECONDS] [COUNTS...]
# SITL_ARGS adds flight-sitl options to every run (e.g. SITL_ARGS=--discovery-server).
set -euo pipefail
build=$(cd "$1" && pwd)
sim_s=${2:-6}
shift $(( $# < 2 ? $# : 2 ))
counts=("$@")
[ ${#counts[@]} -gt 0 ] || counts=(1 3 6 10)
src=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d /tmp/flight-scaling.XXXXXX)
trap 'rm -rf "$work"' EXIT
for n in "${counts[@]}"; do
  mkdir -p "$work/$n"
  "$build/bin/flight-sitl" --lockstep --quiet --seed 3 --vehicles "$n" --spacing 2 \
    --mission "$src/deploy/missions/follow_start.yaml" --follow --ground-pattern hold \
    --formation-link "$src/deploy/links/formation.yaml" --duration "$sim_s" --timeout 170 \
    --run-dir "$work/$n" --json "$work/$n/summary.json" ${SITL_ARGS:-} > "$work/$n/out.txt" 2>&1 || true
  [ -s "$work/$n/summary.json" ] || { echo "$n vehicles: no summary; see:"; tail -20 "$work/$n/out.txt"; exit 1; }
done
python3 - "$work" "$(nproc)" "${counts[@]}" <<'PY'
import json, sys
work, cores, counts = sys.argv[1], sys.argv[2], sys.argv[3:]
print(f"{cores} cores; lockstep at 500 Hz")
print(f"{'vehicles':>8} {'sim (s)':>8} {'wall (s)':>9} {'sim/wall':>9} {'CPU (s)':>8} {'CPU/vehicle (s)':>16} {'CPU/vehicle/sim s':>18} {'ok':>4}")
base = None
for n in counts:
    s = json.load(open(f"{work}/{n}/summary.json"))
    cpu = s["cpu"]["children_s"]
    k = int(n)
    per = cpu / k
    per_sim = per / s["sim_s"] if s["sim_s"] > 0 else 0
    if base is None: base = per_sim
    print(f"{k:>8} {s['sim_s']:>8.1f} {s['wall_s']:>9.1f} {s['realtime_factor']:>9.3f} {cpu:>8.1f} {per:>16.2f} {per_sim:>18.3f} {'yes' if s['ok'] else 'NO':>4}")
PY
