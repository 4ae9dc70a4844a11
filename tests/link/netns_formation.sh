#!/usr/bin/env bash
# A formation across hosts, on one machine: each vehicle's onboard processes (flight-estimator,
# flightd) in a network namespace of its own, joined to the ground's namespace (flight-sim, mocap,
# the discovery server, flight-sitl) by a veth pair on a bridge, like separate computers on one
# Ethernet segment; Fast DDS over UDPv4 only, discovery through Fast DDS's discovery server.
# Checks: the flight completes; every vehicle's traffic went over its link; in lockstep it flies
# exactly as the same formation inside one namespace; a missing namespace is a clear error.
# Makes the namespaces itself and removes them, whatever happens. Needs root (ip netns).
# usage: netns_formation.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
vehicles=3
tag=fn$$                         # namespace and interface names: short (interfaces take 15 characters)
ground=${tag}g
prefix=${tag}v
work=$(mktemp -d /tmp/flight-netns.XXXXXX)
fail() { echo "FAIL: $*"; exit 1; }
cleanup() {
  ip netns del "$ground" 2> /dev/null || true
  for i in $(seq 0 $((vehicles - 1))); do ip netns del "$prefix$i" 2> /dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
[ "$(id -u)" = 0 ] || fail "needs root: ip netns"

ip netns add "$ground"
ip -n "$ground" link set lo up
ip -n "$ground" link add br0 type bridge
ip -n "$ground" addr add 10.77.0.1/24 dev br0
ip -n "$ground" link set br0 up
for i in $(seq 0 $((vehicles - 1))); do
  ns=$prefix$i
  ip netns add "$ns"
  ip -n "$ns" link set lo up
  ip link add "${tag}a$i" type veth peer name "${tag}b$i"
  ip link set "${tag}a$i" netns "$ground"
  ip link set "${tag}b$i" netns "$ns"
  ip -n "$ground" link set "${tag}a$i" master br0 up
  ip -n "$ns" addr add "10.77.0.$((10 + i))/24" dev "${tag}b$i"
  ip -n "$ns" link set "${tag}b$i" up
  ip -n "$ns" route add default via 10.77.0.1
done
echo "namespaces: ground $ground (10.77.0.1), vehicles $prefix{0..$((vehicles - 1))} (10.77.0.10..)"

# Seed 004's formation (as in formation_flight_test): the master follows a ground station's
# sinusoidal y reference at 0.75 m/s peak, each follower a relay of the master's state plus its
# offset over the short-range link model; the stations run on the ground.
args=(--lockstep -q --seed 3 --controller lqr --vehicles "$vehicles" --spacing 2 --safety-distance 1.5
  --mission "$src/deploy/missions/follow_start.yaml" --follow --ground-pattern sine --ground-speed 0 --ground-amplitude 1
  --ground-period 8.4 --formation-link "$src/deploy/links/formation.yaml" --duration 12 --discovery-server)
rc=0
ip netns exec "$ground" "$build/bin/flight-sitl" "${args[@]}" --discovery-address 10.77.0.1 --vehicle-netns "$prefix" \
  --json "$work/netns.json" --run-dir "$work/run-netns" > "$work/netns.log" 2>&1 || rc=$?
grep -E "^result|discovery" "$work/netns.log" || true
if [ $rc -ne 0 ]; then
  tail -30 "$work/netns.log"
  for f in "$work"/run-netns/*.log; do echo "--- $f"; tail -8 "$f"; done
  fail "the formation across namespaces: flight-sitl exit $rc"
fi

# Every vehicle's samples went over its own link, not through shared memory or loopback.
for i in $(seq 0 $((vehicles - 1))); do
  rx=$(ip netns exec "$prefix$i" cat "/sys/class/net/${tag}b$i/statistics/rx_bytes")
  tx=$(ip netns exec "$prefix$i" cat "/sys/class/net/${tag}b$i/statistics/tx_bytes")
  echo "vehicle $i link: received $rx bytes, sent $tx bytes"
  [ "$rx" -gt 200000 ] && [ "$tx" -gt 200000 ] || fail "vehicle $i's link carried almost nothing: its processes did not talk over it"
done

# The same formation inside one namespace (loopback, the server on 127.0.0.1): lockstep makes the
# flight the same, whatever carries it.
FLIGHT_DDS_TRANSPORT=udp "$build/bin/flight-sitl" "${args[@]}" --json "$work/local.json" --run-dir "$work/run-local" \
  > "$work/local.log" 2>&1 || { tail -20 "$work/local.log"; fail "the same formation in one namespace"; }
python3 - "$work/netns.json" "$work/local.json" << 'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert a["ok"] and b["ok"], "both flights must succeed"
va, vb = a["formation"]["vehicles"], b["formation"]["vehicles"]
assert len(va) == len(vb) == 3, "three vehicles each"
fa, fb = a["formation"], b["formation"]
for key in ("min_separation_m", "min_separation_t_s", "min_separation_pair"):
    assert fa[key] == fb[key], f"formation {key}: {fa[key]} across namespaces, {fb[key]} in one"
assert not fa["violation"], "the formation at 0.75 m/s keeps the safety distance"
for x, y in zip(va, vb):
    for phase in ("takeoff", "hover"):
        for key in ("rms_m", "max_m", "samples"):
            p, q = x["phases"][phase][key], y["phases"][phase][key]
            assert p == q, f"{x['name']} {phase} {key}: {p} across namespaces, {q} in one"
    print(f"{x['name']}: take-off rms {100 * x['phases']['takeoff']['rms_m']:.4f} cm, hover rms "
          f"{100 * x['phases']['hover']['rms_m']:.4f} cm: identical across namespaces and in one")
print(f"minimum separation {fa['min_separation_m']:.4f} m ({fa['min_separation_pair']}) at {fa['min_separation_t_s']:.3f} s: "
      "identical")
PY

# A namespace that does not exist is refused before anything starts.
rc=0
"$build/bin/flight-sitl" --lockstep -q --mission "$src/tests/recorder/short_mission.yaml" --vehicle-netns "${tag}none" \
  > "$work/missing.log" 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "no network namespace ${tag}none0" "$work/missing.log" || {
  cat "$work/missing.log"
  fail "a missing namespace: exit $rc"
}
echo "PASS: formation across network namespaces"
