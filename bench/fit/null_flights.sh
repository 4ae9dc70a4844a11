#!/usr/bin/env bash
# False discoveries on the nominal plant: flies the nominal quadrotor through the whole stack on
# five families of manoeuvre (steps and a square, yaw steps, circles, climbs and descents, fast
# dashes; tests/modelfit/fit_*mission.yaml), in turn, in lockstep and in real time, records each
# flight, and diagnoses it against its own model file from the estimate and the IMU (flight-fit's
# default) and from the simulator's truth (--truth). Nothing is missing from the model, so every
# named effect is a false discovery. Prints one row per flight and a closing count.
# Usage: bench/fit/null_flights.sh BUILD_DIR [LOCKSTEP_FLIGHTS] [REALTIME_FLIGHTS] [OUT_DIR]
set -euo pipefail
build=$(cd "$1" && pwd); lockstep=${2:-30}; realtime=${3:-6}; out=${4:-/tmp/flight-null-$$}
src=$(cd "$(dirname "$0")/../.." && pwd)
model=$src/deploy/models/quadrotor.yaml
mkdir -p "$out"
printf '%-14s %-9s %-8s %-40s %-40s\n' flight mode mission "named (estimate + IMU)" "named (truth)"
fly() {
  local tag=$1 mode=$2 mission=$3 seed=$4 dir="$out/$1"
  mkdir -p "$dir"
  local args=(--quiet --seed "$seed" --mission "$src/tests/modelfit/$mission.yaml" --record "$dir/flight.mcap"
              --run-dir "$dir/run" --json "$dir/summary.json")
  [ "$mode" = lockstep ] && args+=(--lockstep)
  if ! "$build/bin/flight-sitl" "${args[@]}" > "$dir/sitl.txt" 2>&1; then
    printf '%-14s %-9s %-8s flight failed: %s\n' "$tag" "$mode" "${mission#fit_}" "$(grep -m1 'result:' "$dir/sitl.txt" || true)"
    return
  fi
  "$build/bin/flight-fit" "$dir/flight.mcap" --model "$model" --json "$dir/estimate.json" > "$dir/estimate.txt" 2>&1 || true
  "$build/bin/flight-fit" "$dir/flight.mcap" --model "$model" --truth --json "$dir/truth.json" > "$dir/truth.txt" 2>&1 || true
  python3 - "$dir" "$tag" "$mode" "$mission" << 'PY'
import json, sys, os
d, tag, mode, mission = sys.argv[1:5]
def named(f):
    try:
        j = json.load(open(os.path.join(d, f)))
    except Exception:
        return "no verdict"
    return " ".join(e["name"] for e in j["effects"]) or "-"
print(f"{tag:<14} {mode:<9} {(mission.replace('fit_', '').replace('_mission', '') if mission != 'fit_mission' else 'steps'):<8} {named('estimate.json'):<40} {named('truth.json'):<40}")
PY
}
families=(fit_mission fit_yaw_mission fit_circle_mission fit_vertical_mission fit_dash_mission)
for i in $(seq 1 "$lockstep"); do
  fly "lockstep$i" lockstep "${families[$(( (i - 1) % 5 ))]}" "$((200 + i))"
done
for i in $(seq 1 "$realtime"); do
  fly "realtime$i" realtime "${families[$(( (i - 1) % 5 ))]}" "$((300 + i))"
done
python3 - "$out" << 'PY'
import json, sys, os, glob
out = sys.argv[1]
for src in ("estimate", "truth"):
    n = bad = 0
    for f in sorted(glob.glob(os.path.join(out, "*", f"{src}.json"))):
        n += 1
        bad += bool(json.load(open(f))["effects"])
    print(f"{src:>8}: {bad} of {n} nominal flights named an effect (false discoveries)")
print(f"files in {out}")
PY
