#!/usr/bin/env bash
# socketcan-vm test: this machine's kernel has no CAN, so the SocketCAN side runs in a throwaway
# Linux guest that has it: Debian's kernel under qemu (TCG, no KVM), booted straight into a
# busybox initramfs that carries the CAN modules, our programs with the libraries ldd names (at
# the same paths), candump, and guest-init, which creates vcan0 and runs the tests.
# Usage: run-can-vm.sh BUILD_DIR. FLIGHT_CAN_VM_CACHE (default /var/cache/flight-can-vm) keeps the
# kernel; FLIGHT_CAN_VM_RATE (default 50) is the loop rate of the guest's flights;
# FLIGHT_CAN_VM_REALTIME=1 adds the flight in real time (guest-init, 3.).
# Exit: 0 all passed, 77 cannot run here (no qemu, or not root for the kernel fetch), else failed.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../../.." && pwd)
build=$(cd "$1" && pwd)
cache=${FLIGHT_CAN_VM_CACHE:-/var/cache/flight-can-vm}
rate=${FLIGHT_CAN_VM_RATE:-50}
for tool in qemu-system-x86_64 busybox cpio candump; do
  command -v "$tool" > /dev/null || { echo "run-can-vm: $tool missing (deploy/install-deps.sh)"; exit 77; }
done
t0=$(date +%s)
mkdir -p "$cache"
rc=0; bash "$here/fetch-kernel.sh" "$cache" || rc=$?
[ $rc -eq 0 ] || exit $rc
kdir="$cache/$(sha256sum "$here/fetch-kernel.sh" | cut -c1-16)"

work=$(mktemp -d /tmp/flight-can-vm.XXXXXX)
trap 'rm -rf "$work"' EXIT
root="$work/root"
mkdir -p "$root"/{bin,dev,proc,sys,tmp,etc,modules,opt/flight/bin,opt/flight/plugins,opt/flight/share}
cp "$(command -v busybox)" "$root/bin/busybox"
cp "$kdir"/modules/*.ko "$kdir/modules/order" "$root/modules/"
install -m 0755 "$here/guest-init" "$root/init"
printf 'root:x:0:0:root:/root:/bin/sh\n' > "$root/etc/passwd"
printf '127.0.0.1 localhost\n' > "$root/etc/hosts"
echo "$rate" > "$root/opt/flight/rate"
echo "${FLIGHT_CAN_VM_REALTIME:-0}" > "$root/opt/flight/realtime"
progs="flightd flight-plugin-vet flight-sim flight-mocap flight-estimator flight-motors flight-sitl flight-can-check can_socket_test flight-can-bench"
for p in $progs; do
  [ -x "$build/bin/$p" ] || { echo "run-can-vm: $build/bin/$p not built"; exit 1; }
  cp "$build/bin/$p" "$root/opt/flight/bin/"
done
cp "$build"/plugins/*.so "$root/opt/flight/plugins/"
cp "$(command -v candump)" "$root/opt/flight/bin/"
cp -r "$src/deploy/models" "$src/deploy/missions" "$src/deploy/config" "$root/opt/flight/share/"
# The lockstep flight keeps the vehicle's configuration: its timeouts are in simulated time.
cp "$root/opt/flight/share/config/flightd.yaml" "$root/opt/flight/share/config/flightd-vehicle.yaml"
# The emulated CPU is many times slower than this one: the real-time flight's flightd accepts older
# estimates and older poses (a real vehicle keeps the configured 0.1 s and 0.2 s).
sed -i "s/^  estimate_timeout_s: .*/  estimate_timeout_s: 1.0/" "$root/opt/flight/share/config/flightd.yaml"
sed -i "s/^  mocap_timeout_s: [0-9.]*/  mocap_timeout_s: 1.0/" "$root/opt/flight/share/config/flightd.yaml"
# Every shared library the programs and plugins need, at the path the loader looks for it.
for f in "$root"/opt/flight/bin/* "$root"/opt/flight/plugins/*.so; do
  ldd "$f" 2> /dev/null | awk '/=> \// {print $3} /^\s*\/lib/ {print $1}'
done | sort -u | while read -r lib; do
  mkdir -p "$root$(dirname "$lib")"
  cp -L "$lib" "$root$lib"
done
# The loader itself (lib64 is a symlink on merged-/usr systems: copy the file behind it).
mkdir -p "$root/lib64"
cp -L /lib64/ld-linux-x86-64.so.2 "$root/lib64/"
(cd "$root" && find . | cpio -o -H newc --quiet | gzip -1) > "$work/initrd.cpio.gz"
t1=$(date +%s)
echo "run-can-vm: initramfs $(du -h "$work/initrd.cpio.gz" | cut -f1), booting $(cat "$kdir/done" | cut -d' ' -f1) ..."

rc=0
timeout 600 qemu-system-x86_64 -machine q35 -accel tcg,thread=multi -cpu max -smp 2 -m 1536 \
  -kernel "$kdir/vmlinuz" -initrd "$work/initrd.cpio.gz" \
  -append "console=ttyS0 quiet loglevel=3 panic=-1 rdinit=/init" \
  -nic none -nographic -no-reboot -monitor none -serial "file:$work/console.log" || rc=$?
t2=$(date +%s)
# The serial console ends its lines with CR LF.
tr -d '\r' < "$work/console.log" > "$work/console.txt" && mv "$work/console.txt" "$work/console.log"
cp "$work/console.log" "$build/can-vm-console.log"
[ $rc -eq 0 ] || echo "run-can-vm: qemu exit $rc$([ $rc -eq 124 ] && echo ' (timed out)')"
echo "run-can-vm: prepare $((t1 - t0)) s, guest $((t2 - t1)) s"
# The bench table is for docs/can.md: keep it beside the build.
sed -n '/FLIGHT-CAN-VM BEGIN bench/,/FLIGHT-CAN-VM END bench/p' "$work/console.log" | grep -v FLIGHT-CAN-VM > "$build/can-bench.txt" || true
grep -v '^FLIGHT-CAN-VM \(BEGIN\|END\)' "$work/console.log" | grep -E '^(FLIGHT-CAN-VM|  \|)' || true
cat "$build/can-bench.txt"
last=$(grep '^FLIGHT-CAN-VM DONE' "$work/console.log" | tail -1 || true)
if [ -z "$last" ]; then
  echo "run-can-vm: the guest did not finish; the console's end:"
  tail -30 "$work/console.log"
  exit 1
fi
nfail=$(grep -c '^FLIGHT-CAN-VM FAIL' "$work/console.log" || true)
npass=$(grep -c '^FLIGHT-CAN-VM PASS' "$work/console.log" || true)
nknown=$(grep -c '^FLIGHT-CAN-VM KNOWN' "$work/console.log" || true)
echo "run-can-vm: $npass passed, $nfail failed, $nknown known limits of the emulated guest"
[ "$last" = "FLIGHT-CAN-VM DONE 0 failed" ] && [ "$nfail" -eq 0 ]
