#!/usr/bin/env bash
# Seed 004's packet-loss study with our stack: the motion-capture link loses each sample with
# probability p (Bernoulli, lib/link), the controller flies can_hover.yaml (take-off, 6 s hover,
# a 0.5 m step, land) in lockstep, several seeds per p. Prints, per p: flights completed, hover
# RMS and max (median over seeds), and how many ended in flightd's estimate failsafe.
# Usage: loss_sweep.sh BUILD_DIR [CONTROLLER] [SEEDS] [RATE_HZ]
set -euo pipefail
build=$(cd "$1" && pwd)
controller=${2:-lqr}
seeds=${3:-3}
rate=${4:-500}
src=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d /tmp/flight-loss-sweep.XXXXXX)
trap 'rm -rf "$work"' EXIT
printf "controller %s, loop %s Hz, mocap 100 Hz, %s seeds per loss rate\n" "$controller" "$rate" "$seeds"
printf "%6s %9s %14s %14s %10s\n" "loss" "complete" "hover rms cm" "hover max cm" "failsafes"
for p in 0 0.1 0.2 0.3 0.4 0.5 0.6 0.7 0.8 0.85 0.9 0.95; do
  echo "link: {loss: $p}" > "$work/link.yaml"
  ok=0; fs=0; rms=(); mx=()
  for s in $(seq 1 "$seeds"); do
    run="$work/run-$p-$s"
    mkdir -p "$run"
    "$build/bin/flight-sitl" --lockstep --quiet --controller "$controller" --seed "$s" --rate "$rate" \
      --mission "$src/deploy/missions/can_hover.yaml" --mocap-link "$work/link.yaml" \
      --run-dir "$run" --json "$run/summary.json" > "$run/out.txt" 2>&1 || true
    grep -q "failsafe:" "$run/flightd.log" 2> /dev/null && fs=$((fs + 1))
    grep -q '"ok": true' "$run/summary.json" 2> /dev/null || continue
    ok=$((ok + 1))
    # hover figures of completed flights only
    r=$(grep -A12 '"hover": {' "$run/summary.json" 2> /dev/null | grep -m1 '"rms_m"' | tr -dc '0-9.e-' || true)
    m=$(grep -A12 '"hover": {' "$run/summary.json" 2> /dev/null | grep -m1 '"max_m"' | tr -dc '0-9.e-' || true)
    [ -n "$r" ] && rms+=("$r") && mx+=("$m")
  done
  med() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {if (NR) printf "%.2f", 100 * a[int((NR + 1) / 2)]; else printf "-"}'; }
  printf "%5.0f%% %6d/%-2d %14s %14s %10d\n" "$(awk -v p="$p" 'BEGIN{print 100*p}')" "$ok" "$seeds" \
    "$(med "${rms[@]:-}")" "$(med "${mx[@]:-}")" "$fs"
done
