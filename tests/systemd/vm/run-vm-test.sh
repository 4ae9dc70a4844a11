#!/usr/bin/env bash
# systemd-vm test: boots a throwaway Debian 12 guest under qemu (TCG: there is no KVM here) with
# the freshly built flightd package in a 9p share, and lets guest-test.sh install it and check
# the units, a hover, restart on kill -9, the watchdog on SIGSTOP, a removed plugin, upgrade and
# purge under a real systemd as PID 1.
# Usage: run-vm-test.sh BUILD_DIR. FLIGHT_VM_CACHE (default /var/cache/flight-vm) keeps the guest
# image between runs; FLIGHT_VM_RATE (default 50) is the loop rate in the guest.
# Exit: 0 all passed, 77 skipped (not root, or deploy/install-deps.sh not run), else failed.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "$1" && pwd)
cache=${FLIGHT_VM_CACHE:-/var/cache/flight-vm}
rate=${FLIGHT_VM_RATE:-50}
command -v qemu-system-x86_64 > /dev/null || { echo "run-vm-test: qemu-system-x86_64 missing (deploy/install-deps.sh)"; exit 77; }

t0=$(date +%s)
rc=0; bash "$here/build-image.sh" "$cache" || rc=$?
[ $rc -eq 0 ] || exit $rc
img="$cache/$(cat "$here/build-image.sh" "$here"/guest/* | sha256sum | cut -c1-16)"  # build-image.sh's key
t1=$(date +%s)

share=$(mktemp -d /tmp/flight-vm-share.XXXXXX)
trap 'rm -rf "$share"' EXIT
chmod 0755 "$share"
echo "run-vm-test: packaging ..."
(cd "$build" && cpack -G DEB -B "$share/cpack" > "$share/cpack.log" 2>&1) || { cat "$share/cpack.log"; exit 1; }
cp "$share"/cpack/flightd_*.deb "$share/flightd.deb"
rm -rf "$share/cpack"
cp "$here/guest-test.sh" "$share/"
echo "$rate" > "$share/rate"
t2=$(date +%s)

echo "run-vm-test: booting the guest (image $(cat "$img/done"))"
# -smp 2 with multi-threaded TCG: one vCPU per host core. snapshot=on: the cached image is never
# written. The whole run is bounded: a hung guest fails the test instead of CI.
rc=0
timeout 900 qemu-system-x86_64 \
  -machine q35 -accel tcg,thread=multi -cpu max -smp 2 -m 2048 \
  -kernel "$img/vmlinuz" -initrd "$img/initrd.cpio.gz" \
  -append "console=ttyS0 root=/dev/vda rw quiet loglevel=3 systemd.unit=flight-vm-test.target systemd.show_status=false panic=-1" \
  -drive "file=$img/disk.ext4,format=raw,if=virtio,snapshot=on" \
  -virtfs "local,path=$share,mount_tag=share,security_model=none,id=share" \
  -nic none -nographic -no-reboot -monitor none -serial "file:$share/console.log" || rc=$?
t3=$(date +%s)
cp "$share/console.log" "$build/systemd-vm-console.log" 2> /dev/null || true
cp "$share/journal.txt" "$build/systemd-vm-journal.txt" 2> /dev/null || true
cp "$share"/stats-*.json "$build/" 2> /dev/null || true
[ $rc -eq 0 ] || echo "run-vm-test: qemu exit $rc$([ $rc -eq 124 ] && echo ' (timed out)')"

echo "run-vm-test: image $((t1 - t0)) s, package $((t2 - t1)) s, guest $((t3 - t2)) s"
if [ ! -s "$share/results" ]; then
  echo "run-vm-test: the guest wrote no results; the console's end:"
  tail -40 "$share/console.log"
  exit 1
fi
cat "$share/results"
# The guest's verdict line is "N failed"; no such line means the script did not finish.
last=$(tail -1 "$share/results")
passed=$(grep -c '^PASS' "$share/results" || true)
nfail=$(grep -c '^FAIL' "$share/results" || true)
nskip=$(grep -c '^SKIP' "$share/results" || true)
nknown=$(grep -c '^KNOWN' "$share/results" || true)
echo "$passed passed, $nfail failed, $nskip skipped ($nknown known limits)"
if [ "$nfail" -gt 0 ] && [ -s "$share/journal.txt" ]; then
  # The whole journal stays in the build tree; the lines that usually explain a failure go to
  # the test's output, where a CI log shows them.
  echo "run-vm-test: the flight units' warnings, errors and exits from the guest's journal:"
  grep -E 'flightd\[|flight-[a-z]+\[|flight[a-z-]*\.service: (Main process|Failed|Watchdog)' "$share/journal.txt" \
    | grep -iE 'warn|error|assert|terminate|abort|exited|failed|watchdog|refused' | tail -40
fi
[ "$last" = "0 failed" ] && [ "$nfail" -eq 0 ] && exit 0
[ "$nfail" -gt 0 ] || echo "run-vm-test: the guest script stopped before its end (see $build/systemd-vm-journal.txt)"
exit 1
