#!/usr/bin/env bash
# Why the sensor-to-actuator target cannot be met here: a chain of N bare Fast DDS hops (relay
# processes that only pass the sample on, nothing else running) against the yardstick,
# (N + 1) x the p99 of one bare hop, measured in alternating rounds in the same command.
# Usage: dds_chain.sh BUILD_DIR [ROUNDS] [SECONDS] [MAX_HOPS]
set -euo pipefail
build=$1; rounds=${2:-3}; seconds=${3:-10}; max_hops=${4:-3}
ping=$build/bin/flight-dds-ping
[ -x "$ping" ] || { echo "dds_chain: $ping not built"; exit 2; }
domain=$((30 + $$ % 8))
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT
printf '%-6s %-5s %6s %9s %9s %9s %9s\n' round hops n p50_us p99_us p999_us max_us
declare -A p99s
for r in $(seq 1 "$rounds"); do
  for n in $(seq 1 "$max_hops"); do
    pids=()
    for k in $(seq 0 $((n - 1))); do
      "$ping" pong --domain "$domain" --stage "$k" --hops "$n" & pids+=($!)
    done
    sleep 1
    # n p50 p90 p99 p999 max
    read -r cnt p50 _ p99 p999 mx < <("$ping" ping --domain "$domain" --seconds "$seconds" --one-way)
    cleanup
    printf '%-6s %-5s %6s %9s %9s %9s %9s\n' "$r" "$n" "$cnt" "$p50" "$p99" "$p999" "$mx"
    p99s[$r,$n]=$p99
  done
done
echo
echo "per round: the N-hop chain's p99 against (N + 1) x that round's one-hop p99"
for r in $(seq 1 "$rounds"); do
  one=${p99s[$r,1]}
  for n in $(seq 2 "$max_hops"); do
    awk -v r="$r" -v n="$n" -v c="${p99s[$r,$n]}" -v o="$one" \
      'BEGIN { t = (n + 1) * o; printf "round %s: %d hops p99 %.0f us, target %.0f us: %s\n", r, n, c, t, (c < t ? "met" : "missed") }'
  done
done
