#!/usr/bin/env bash
# What DDS-Security (and the UDP-only transport of the systemd units) costs: the bare one-hop ping-pong (flight-dds-ping, ping and pong in separate
# processes, 500 Hz) and a lockstep flight of the default mission, open and under the governance
# make-keys.sh writes with --protection none (authentication and access control only), sign
# (GMAC) and encrypt (AES-GCM). The conditions take turns, round after round, so that a change
# of machine load falls on all of them alike; the table gives the median over rounds of each
# round's percentiles and the ratio against the open run.
# Usage: security_cost.sh BUILD_DIR [ROUNDS] [--no-flight]
set -euo pipefail
build=$(cd "$1" && pwd)
rounds=${2:-3}
flight=1
[ "${3:-}" = --no-flight ] && flight=0
src=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d /tmp/flight-security-cost.XXXXXX)
trap 'kill $(jobs -p) 2> /dev/null || true; rm -rf "$work"' EXIT
conds=(open open-udp none sign encrypt)
for c in none sign encrypt; do
  bash "$src/deploy/security/make-keys.sh" "$work/$c" --profile simulation --protection "$c" \
    --extra 'flight-bench-ping:bench/ping:bench/pong' --extra 'flight-bench-pong:bench/pong:bench/ping' > /dev/null
done
domain=$((200 + $$ % 30))
# open: no security, Fast DDS's default transports (shared memory and UDP); open-udp: UDP only,
# as the systemd units run (deploy/etc/flight.env).
env_for() {
  case $1 in
    open) echo "FLIGHT_DDS_SECURITY=" ;;
    open-udp) echo "FLIGHT_DDS_TRANSPORT=udp" ;;
    *) echo "FLIGHT_DDS_SECURITY=$work/$1" ;;
  esac
}

echo "one-hop ping-pong, 500 Hz for 5 s, $rounds rounds (one-way latency, us)"
for r in $(seq 1 "$rounds"); do
  for c in "${conds[@]}"; do
    env "$(env_for "$c")" "$build/bin/flight-dds-ping" pong --domain "$domain" > "$work/pong-$c.log" 2>&1 &
    pong=$!
    sleep 1
    if env "$(env_for "$c")" "$build/bin/flight-dds-ping" ping --domain "$domain" --seconds 5 --rate 500 \
         > "$work/ping-$c-$r.txt" 2> "$work/ping-$c-$r.err"; then
      printf "  round %d %-8s %s\n" "$r" "$c" "$(cat "$work/ping-$c-$r.txt")"
    else
      printf "  round %d %-8s failed: %s\n" "$r" "$c" "$(tail -1 "$work/ping-$c-$r.err")"
    fi
    kill "$pong" 2> /dev/null; wait "$pong" 2> /dev/null || true
  done
done
# Median over rounds of column $2 of a condition's result lines ("open-[0-9]" so that "open" does
# not take in "open-udp").
med() { cat "$work"/ping-"$1"-[0-9]*.txt 2> /dev/null | awk -v k="$2" '{print $k}' | sort -g \
          | awk '{a[NR]=$1} END {if (NR) print a[int((NR + 1) / 2)]; else print "nan"}'; }
printf "\n%-9s %9s %9s %9s %9s   %s\n" "security" "p50 us" "p99 us" "p99.9 us" "max us" "p50 / p99 vs open"
for c in "${conds[@]}"; do
  printf "%-9s %9s %9s %9s %9s   %s\n" "$c" "$(med "$c" 2)" "$(med "$c" 4)" "$(med "$c" 5)" "$(med "$c" 6)" \
    "$(awk -v a="$(med "$c" 2)" -v b="$(med open 2)" -v c="$(med "$c" 4)" -v d="$(med open 4)" \
         'BEGIN { printf "%.2fx / %.2fx", a / b, c / d }')"
done

[ $flight = 1 ] || exit 0
echo
echo "lockstep flight of the default mission (every process secured alike), $rounds rounds"
for r in $(seq 1 "$rounds"); do
  for c in "${conds[@]}"; do
    t0=$(date +%s.%N)
    if env "$(env_for "$c")" "$build/bin/flight-sitl" --lockstep --quiet --run-dir "$work/flight-$c-$r" \
         --json "$work/flight-$c-$r.json" > "$work/flight-$c-$r.out" 2>&1; then
      awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f\n", b - a }' > "$work/wall-$c-$r.txt"
      printf "  round %d %-8s %s s wall\n" "$r" "$c" "$(cat "$work/wall-$c-$r.txt")"
    else
      printf "  round %d %-8s failed: %s\n" "$r" "$c" "$(grep -m1 -E "^result|error|failed" "$work/flight-$c-$r.out" || tail -1 "$work/flight-$c-$r.out")"
    fi
  done
done
wmed() { cat "$work"/wall-"$1"-[0-9]*.txt 2> /dev/null | sort -g | awk '{a[NR]=$1} END {if (NR) print a[int((NR + 1) / 2)]; else print "nan"}'; }
printf "\n%-9s %12s %10s\n" "security" "wall s" "vs open"
for c in "${conds[@]}"; do
  printf "%-9s %12s %9.2fx\n" "$c" "$(wmed "$c")" "$(awk -v a="$(wmed "$c")" -v b="$(wmed open)" 'BEGIN { print a / b }')"
done
