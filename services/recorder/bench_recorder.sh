#!/usr/bin/env bash
# Recorder cost while a real-time flight runs: CPU of flight-recorder as % of one core (from
# /proc/PID/stat over the flight only), bytes/s written, and dropped samples, for each chunk
# compression, and the CPU per recorded message (steadier than the share when flights differ).
# Beside it on the same flight runs the baseline, `flight-recorder record --discard`: the same
# readers with the same QoS, every sample dropped, so its CPU is what Fast DDS alone costs to
# deliver those samples on this host; `ratio` is recorder / baseline.
# Prints a table, one row per run, and the median of each compression's runs.
# usage: bench_recorder.sh [BUILD_DIR] [RATE_HZ] [MISSION]   (defaults: build, 1000, default mission)
# environment: COMPRESSIONS (default "zstd none"), RUNS per compression (default 1, interleaved),
#   RECORDER (a flight-recorder binary to measure instead of BUILD_DIR's, e.g. an older build),
#   CAN=1 to fly through flight-motors and the simulated ESCs on a loopback bus, as the demo does.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../../build}
rate=${2:-1000}
mission=${3:-$here/../../deploy/missions/default.yaml}
recorder=${RECORDER:-$build/bin/flight-recorder}
read -r -a comps <<< "${COMPRESSIONS:-zstd none}"
runs=${RUNS:-1}
work=$(mktemp -d /tmp/flight-recorder-bench.XXXXXX)
trap 'rm -rf "$work"' EXIT
tck=$(getconf CLK_TCK)
cpu_ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }

printf '%-12s %8s %10s %10s %10s %12s %10s %8s %9s %10s %7s\n' compression rate_hz flight_s cpu_pct us_per_msg bytes_per_s msgs drops \
  base_pct base_msgs ratio
for run in $(seq 1 "$runs"); do
  for comp in "${comps[@]}"; do
    domain=$((100 + RANDOM % 100))
    out="$work/$comp-$run.mcap"
    can=()
    [ "${CAN:-0}" = 1 ] && can=(--can "udp:$((40000 + RANDOM % 20000))")
    FLIGHT_DOMAIN_ID=$domain "$recorder" record --out "$out" --compression "$comp" --domain "$domain" \
      > "$work/$comp-$run-recorder.log" 2>&1 &
    rec=$!
    FLIGHT_DOMAIN_ID=$domain "$recorder" record --discard --domain "$domain" > "$work/$comp-$run-baseline.log" 2>&1 &
    base=$!
    sleep 1
    c0=$(cpu_ticks "$rec"); b0=$(cpu_ticks "$base"); t0=$(date +%s.%N)
    "$build/bin/flight-sitl" --rate "$rate" --mission "$mission" --domain "$domain" -q --run-dir "$work/run-$comp-$run" \
      "${can[@]}" > "$work/$comp-$run-sitl.log" 2>&1 || { echo "flight failed:" >&2; tail -5 "$work/$comp-$run-sitl.log" >&2; }
    grep -h "^result:" "$work/$comp-$run-sitl.log" | sed 's/^/  flight /' >&2 || true
    c1=$(cpu_ticks "$rec"); b1=$(cpu_ticks "$base"); t1=$(date +%s.%N)
    kill -INT "$rec" "$base"; wait "$rec" || true; wait "$base" || true
    size=$(stat -c %s "$out")
    msgs=$(sed -n 's/.* \([0-9]*\) messages, .*/\1/p' "$work/$comp-$run-recorder.log" | tail -1)
    drops=$(sed -n 's/.* \([0-9]*\) dropped, .*/\1/p' "$work/$comp-$run-recorder.log" | tail -1)
    base_msgs=$(sed -n 's/.* \([0-9]*\) messages discarded/\1/p' "$work/$comp-$run-baseline.log" | tail -1)
    grep -h "cpu split" "$work/$comp-$run-recorder.log" | sed 's/^flight-recorder \[info\] /  /' >&2 || true
    awk -v c="$comp" -v r="$rate" -v c0="$c0" -v c1="$c1" -v t0="$t0" -v t1="$t1" -v tck="$tck" -v size="$size" \
        -v msgs="$msgs" -v drops="$drops" -v b0="$b0" -v b1="$b1" -v bmsgs="${base_msgs:-0}" 'BEGIN {
      w = t1 - t0; cpu = (c1 - c0) / tck; bcpu = (b1 - b0) / tck
      printf "%-12s %8d %10.1f %10.2f %10.2f %12.0f %10d %8s %9.2f %10d %7.2f\n", c, r, w, 100 * cpu / w,
        (msgs > 0 ? 1e6 * cpu / msgs : 0), size / w, msgs, drops, 100 * bcpu / w, bmsgs, (bcpu > 0 ? cpu / bcpu : 0) }' \
      | tee -a "$work/rows"
  done
done
if [ "$runs" -gt 1 ]; then
  for comp in "${comps[@]}"; do
    for col in 4 5 9 11; do
      case $col in 4) unit='% of one core (recorder)';; 5) unit='us per message (recorder)';;
        9) unit='% of one core (baseline: Fast DDS alone)';; 11) unit='recorder / baseline';; esac
      awk -v c="$comp" -v k="$col" '$1 == c { print $k }' "$work/rows" | sort -g |
        awk -v c="$comp" -v u="$unit" \
          '{ v[NR] = $1 } END { printf "median %-5s %7.2f %s (%d runs)\n", c, (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2), u, NR }'
    done
  done
fi
