#!/usr/bin/env bash
# The Debian package cpack makes from this build holds what a companion computer needs, and its
# control data creates the user, marks /etc/flight as conffiles and depends on its libraries.
# Usage: check_package.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
(cd "$build" && cpack -G DEB -B "$out" > "$out/cpack.log" 2>&1) || { cat "$out/cpack.log"; exit 1; }
deb=$(ls "$out"/flightd_*.deb)
echo "package: $(basename "$deb"), $(du -k "$deb" | cut -f1) kB"
dpkg-deb -c "$deb" > "$out/contents"
status=0
need() {
  # $1: path in the package; $2 (optional): owner/group it must have
  local line
  line=$(awk -v p="./$1" '$6 == p || $6 == p"/"' "$out/contents")
  if [ -z "$line" ]; then echo "missing: /$1"; status=1; return; fi
  if [ -n "${2:-}" ] && [ "$(awk '{print $2}' <<< "$line")" != "$2" ]; then echo "/$1 is owned by $(awk '{print $2}' <<< "$line"), not $2"; status=1; fi
}
for b in flightd flightctl flight-estimator flight-mocap flight-sim flight-recorder flight-motors; do need "usr/bin/$b" root/root; done
for p in pid_cascade lqr state_feedback_observer lpf_pid heli2dof_lpf_pid; do need "usr/lib/flight/plugins/$p.so" root/root; done
need usr/lib/flight/plugins root/root
need usr/sbin/flight-make-keys root/root
for u in flightd flight-estimator flight-mocap flight-sim flight-recorder flight-motors; do need "usr/lib/systemd/system/$u.service"; done
for t in flight flight-hardware flight-simulation; do need "usr/lib/systemd/system/$t.target"; done
for f in flightd.yaml flight.env flight-sim.env models/quadrotor.yaml models/heli2dof.yaml missions/default.yaml; do need "etc/flight/$f" root/root; done
# No plugin directory the flight user could write to, and nothing writable by others.
if awk '$1 ~ /^.......w/ || $1 ~ /^....w/' "$out/contents" | grep -q .; then
  echo "group- or world-writable entries:"; awk '$1 ~ /^.......w/ || $1 ~ /^....w/' "$out/contents"; status=1
fi

dpkg-deb -e "$deb" "$out/control"
for f in postinst prerm postrm conffiles; do [ -f "$out/control/$f" ] || { echo "control: no $f"; status=1; }; done
grep -qx /etc/flight/flightd.yaml "$out/control/conffiles" || { echo "conffiles: no /etc/flight/flightd.yaml"; status=1; }
grep -q "useradd --system" "$out/control/postinst" || { echo "postinst creates no system user"; status=1; }
grep -q "daemon-reload" "$out/control/postinst" || { echo "postinst does not reload systemd"; status=1; }
depends=$(dpkg-deb -f "$deb" Depends)
echo "Depends: $depends"
for lib in libfastrtps libyaml-cpp libsystemd0 passwd; do
  grep -q "$lib" <<< "$depends" || { echo "Depends lacks $lib"; status=1; }
done
[ $status -eq 0 ] && echo "package: ok"
exit $status
