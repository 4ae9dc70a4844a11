#!/usr/bin/env bash
# The four quadrotor plugins side by side: each flies deploy/missions/compare.yaml (hover, a 1 m
# step, two laps of a 0.5 m circle at 0.52 m/s) in lockstep through every process, once as
# shipped and once without the reference's acceleration fed forward, then their step() is timed.
# Prints one table (docs/plugins.md, "Controllers compared") and leaves each flight's summary, log
# and plot under OUT_DIR.
# Usage: bench/compare_plugins.sh BUILD_DIR [OUT_DIR]
set -euo pipefail
build=${1:?usage: compare_plugins.sh BUILD_DIR [OUT_DIR]}
src=$(cd "$(dirname "$0")/.." && pwd)
out=${2:-$build/compare-plugins}
mkdir -p "$out"

# name | plugin | params as shipped | the same without acceleration feed-forward
flights=(
  "pid_cascade|pid_cascade||acceleration_feedforward: false"
  "lqr|lqr||reference: {acceleration_feedforward: false}"
  "state_feedback_observer|state_feedback_observer||position: {acceleration_feedforward: false}"
  "state_feedback_observer (bandwidth ratio 3)|state_feedback_observer|$src/plugins/state_feedback_observer/params/bandwidth_ratio_3.yaml|position: {c_xdot: -0.2, c_ydot: 0.2, c_x: 0.67, c_y: 0.67, acceleration_feedforward: false}"
  "lpf_pid|lpf_pid||acceleration_feedforward: false"
)

fly() {  # tag plugin params-file
  local args=(--lockstep --quiet --seed 1 --mission "$src/deploy/missions/compare.yaml" --controller "$2"
              --run-dir "$out/$1" --json "$out/$1.json" --plot "$out/$1.svg" --timeout 900)
  [ -n "$3" ] && args+=(--params "$3")
  if ! "$build/bin/flight-sitl" "${args[@]}" > "$out/$1.txt" 2>&1; then
    echo "compare_plugins: the $1 flight failed, see $out/$1.txt" >&2
    tail -5 "$out/$1.txt" >&2
    exit 1
  fi
}

i=0
for f in "${flights[@]}"; do
  IFS='|' read -r name plugin params noff <<< "$f"
  i=$((i + 1))
  echo "compare_plugins: [$i/${#flights[@]}] $name" >&2
  fly "p$i" "$plugin" "$params"
  echo "$noff" > "$out/p$i-noff.yaml"
  fly "p$i-noff" "$plugin" "$out/p$i-noff.yaml"
done

echo "compare_plugins: timing step()" >&2
"$build/bin/bench_plugin_step" --benchmark_format=json --benchmark_out="$out/step.json" > /dev/null

printf '%s\n' "${flights[@]}" > "$out/flights.txt"
python3 - "$out" <<'EOF'
import json, sys
out = sys.argv[1]
step_ns = {}
for b in json.load(open(f"{out}/step.json"))["benchmarks"]:
    if b.get("aggregate_name") == "median":
        step_ns[b["run_name"].split("/")[1]] = b["cpu_time"]
rows = [line.split("|") for line in open(f"{out}/flights.txt").read().splitlines() if line]
print(f"{'plugin':44} {'hover rms':>9} {'overshoot':>9} {'settling':>8} {'circle rms':>10} {'no ff':>8} {'effort':>9} {'step()':>7}")
print(f"{'':44} {'cm':>9} {'%':>9} {'s (5 %)':>8} {'cm':>10} {'cm':>8} {'rad/s':>9} {'ns':>7}")
for i, (name, plugin, _, _) in enumerate(rows, 1):
    s, n = json.load(open(f"{out}/p{i}.json")), json.load(open(f"{out}/p{i}-noff.json"))
    print(f"{name:44} {s['hover']['rms_m'] * 100:9.2f} {s['step']['overshoot_pct']:9.1f} {s['step']['settling_s']:8.2f}"
          f" {s['circle']['rms_m'] * 100:10.2f} {n['circle']['rms_m'] * 100:8.2f} {s['circle']['effort_rms_radps']:9.1f}"
          f" {step_ns.get(plugin, float('nan')):7.0f}")
print("effort: RMS of the rotors' speed less the hover speed over the circle; step(): median CPU time of one call")
EOF
