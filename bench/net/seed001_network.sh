#!/usr/bin/env bash
# Seed 001's networked setting with our stack: poses every 35 ms over a link with an exponential
# delay of mean 30 ms (re-ordering allowed), state feedback + observer, can_hover.yaml in
# lockstep; the estimator fusing each pose when it was seen (its history) or when it arrived.
# Prints per phase: tracking RMS and the estimate's RMS error, median over seeds.
# Usage: seed001_network.sh BUILD_DIR [SEEDS]
set -euo pipefail
build=$(cd "$1" && pwd)
seeds=${2:-3}
src=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d /tmp/flight-s001-net.XXXXXX)
trap 'rm -rf "$work"' EXIT
echo "link: {latency_exp_mean_s: 0.030, fifo: false}" > "$work/link.yaml"
printf "%-26s %-8s %14s %14s\n" "estimator" "phase" "track rms cm" "est rms mm"
for mode in compensated at-arrival; do
  extra=""; [ "$mode" = at-arrival ] && extra="--no-delay-compensation"
  for s in $(seq 1 "$seeds"); do
    "$build/bin/flight-sitl" --lockstep --quiet --controller state_feedback_observer --seed "$s" --mocap-rate 28.571 \
      --mocap-link "$work/link.yaml" $extra --mission "$src/deploy/missions/can_hover.yaml" \
      --run-dir "$work/$mode-$s" --json "$work/$mode-$s.json" > /dev/null 2>&1 || echo "($mode seed $s: flight failed)"
  done
  for phase in takeoff hover step land; do
    vals() { for s in $(seq 1 "$seeds"); do
      grep -A14 "\"$phase\": {" "$work/$mode-$s.json" 2> /dev/null | grep -m1 "\"$1\"" | sed 's/.*: *//; s/,$//'; done | grep . | sort -g; }
    med() { awk -v k="$1" '{a[NR]=$1} END {if (NR) printf "%.2f", k * a[int((NR + 1) / 2)]; else printf "-"}'; }
    printf "%-26s %-8s %14s %14s\n" "$mode" "$phase" "$(vals rms_m | med 100)" "$(vals estimate_rms_m | med 1000)"
  done
done
