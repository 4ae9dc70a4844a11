#!/usr/bin/env bash
# Recorder cost while a real-time flight runs: CPU of flight-recorder as % of one core (from
# /proc/PID/stat over the flight only), bytes/s written, and dropped samples, with zstd and with
# no compression. Prints a table.
# usage: bench_recorder.sh [BUILD_DIR] [RATE_HZ] [MISSION]   (defaults: build, 1000, default mission)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../../build}
rate=${2:-1000}
mission=${3:-$here/../../deploy/missions/default.yaml}
work=$(mktemp -d /tmp/flight-recorder-bench.XXXXXX)
trap 'rm -rf "$work"' EXIT
tck=$(getconf CLK_TCK)
cpu_ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }

printf '%-12s %8s %10s %10s %12s %10s %8s\n' compression rate_hz flight_s cpu_pct bytes_per_s msgs drops
for comp in zstd none; do
  domain=$((100 + RANDOM % 100))
  out="$work/$comp.mcap"
  FLIGHT_DOMAIN_ID=$domain "$build/bin/flight-recorder" record --out "$out" --compression "$comp" --domain "$domain" \
    > "$work/$comp-recorder.log" 2>&1 &
  rec=$!
  sleep 1
  c0=$(cpu_ticks "$rec"); t0=$(date +%s.%N)
  "$build/bin/flight-sitl" --rate "$rate" --mission "$mission" --domain "$domain" -q --run-dir "$work/run-$comp" \
    > "$work/$comp-sitl.log" 2>&1 || { echo "flight failed:"; tail -5 "$work/$comp-sitl.log"; }
  c1=$(cpu_ticks "$rec"); t1=$(date +%s.%N)
  kill -INT "$rec"; wait "$rec" || true
  size=$(stat -c %s "$out")
  msgs=$(sed -n 's/.* \([0-9]*\) messages, .*/\1/p' "$work/$comp-recorder.log" | tail -1)
  drops=$(sed -n 's/.* \([0-9]*\) dropped.*/\1/p' "$work/$comp-recorder.log" | tail -1)
  awk -v c="$comp" -v r="$rate" -v c0="$c0" -v c1="$c1" -v t0="$t0" -v t1="$t1" -v tck="$tck" -v size="$size" \
      -v msgs="$msgs" -v drops="$drops" 'BEGIN {
    w = t1 - t0; printf "%-12s %8d %10.1f %10.2f %12.0f %10d %8s\n", c, r, w, 100 * (c1 - c0) / tck / w, size / w, msgs, drops }'
done
