#!/usr/bin/env bash
# Every flight unit installed into a scratch root passes `systemd-analyze verify`, and
# flightd.service's exposure score (`systemd-analyze security --offline=true`) is at most the bound.
# The example drop-in that lets the sensor path run real-time passes verify on the units it is
# for and lifts their RestrictRealtime=. Prints every unit's score. Usage: check_units.sh BUILD_DIR [MAX_SCORE]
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
# The sensor path's real-time drop-in, installed as its comment says.
dropin="$root/usr/share/doc/flightd/examples/sensor-path.service.d/realtime.conf"
[ -f "$dropin" ] || { echo "check_units: the sensor-path drop-in was not installed"; exit 1; }
for u in flight-estimator.service flight-mocap.service; do
  mkdir -p "$root/etc/systemd/system/$u.d" && cp "$dropin" "$root/etc/systemd/system/$u.d/"
  out=$(cd "$unitdir" && systemd-analyze verify --root="$root" "$u" 2>&1) || { echo "verify $u + drop-in: exit $?"; status=1; }
  if [ -n "$out" ]; then echo "verify $u + drop-in:"; echo "$out"; status=1; fi
  sec=$(systemd-analyze security --offline=true --root="$root" "$u" 2>&1)
  if grep -q "✗ RestrictRealtime=" <<< "$sec"; then
    echo "verify $u + drop-in: ok, real-time allowed; $(grep "Overall exposure level" <<< "$sec")"
  else
    echo "verify $u + drop-in: RestrictRealtime= still on"; status=1
  fi
done
exit $status
