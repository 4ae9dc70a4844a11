#!/usr/bin/env bash
# Every flight unit installed into a scratch root passes `systemd-analyze verify`, and
# flightd.service's exposure score (`systemd-analyze security --offline=true`) is at most the bound.
# The sensor path's units (sim, mocap, estimator) allow real-time scheduling, the recorder's does
# not. Prints every unit's score. Usage: check_units.sh BUILD_DIR [MAX_SCORE]
set -euo pipefail
build=$1
max=${2:-2.5}
root=$(mktemp -d)
trap 'rm -rf "$root"' EXIT

DESTDIR="$root" cmake --install "$build" --prefix /usr > "$root.install.log" 2>&1 || { cat "$root.install.log"; exit 1; }
rm -f "$root.install.log"
unitdir="$root/usr/lib/systemd/system"
units=$(cd "$unitdir" && ls flight*.service flight*.target)
# verify resolves dependencies (sysinit.target, network.target ...) inside the root: give it the
# host's own units, which take no precedence over ours (-n: no overwrite).
cp -an /usr/lib/systemd/system/. "$unitdir/"
# ExecStart's programs must exist in the root (the build installs them all, flight-motors too).
[ -x "$root/usr/bin/flight-motors" ] || { echo "check_units: flight-motors was not installed"; exit 1; }
mkdir -p "$root/bin" && cp /bin/sh "$root/bin/sh"

status=0
for u in $units; do
  # verify prints problems but returns 0 for some of them: any output is a failure.
  out=$(cd "$unitdir" && systemd-analyze verify --root="$root" "$u" 2>&1) || { echo "verify $u: exit $?"; status=1; }
  if [ -n "$out" ]; then
    echo "verify $u:"; echo "$out"; status=1
  else
    echo "verify $u: ok"
  fi
done

for u in $units; do
  case $u in *.service) ;; *) continue ;; esac
  line=$(systemd-analyze security --offline=true --root="$root" "$u" 2>&1 | grep "Overall exposure level" || true)
  score=$(sed -n 's/.*: \([0-9.]*\) .*/\1/p' <<< "$line")
  if [ -z "$score" ]; then
    echo "security $u: no score"; systemd-analyze security --offline=true --root="$root" "$u" 2>&1 | tail -5; status=1
    continue
  fi
  echo "security $u: $score"
  if [ "$u" = flightd.service ] && awk -v s="$score" -v m="$max" 'BEGIN { exit !(s > m) }'; then
    echo "flightd.service exposure $score is above $max:"
    systemd-analyze security --offline=true --root="$root" "$u" 2>&1 | grep "✗"
    status=1
  fi
done
# The sensor path's units allow real-time scheduling (their processes run SCHED_FIFO by default):
# RestrictRealtime= is lifted there, and only there among the sensor path and the recorder.
for u in flight-sim.service flight-estimator.service flight-mocap.service; do
  sec=$(systemd-analyze security --offline=true --root="$root" "$u" 2>&1)
  if grep -q "✗ RestrictRealtime=" <<< "$sec"; then
    echo "security $u: real-time allowed"
  else
    echo "security $u: RestrictRealtime= is still on: the sensor path cannot run SCHED_FIFO"; status=1
  fi
done
sec=$(systemd-analyze security --offline=true --root="$root" flight-recorder.service 2>&1)
if grep -q "✗ RestrictRealtime=" <<< "$sec"; then echo "security flight-recorder.service: real-time allowed, it should not be"; status=1; fi
exit $status
