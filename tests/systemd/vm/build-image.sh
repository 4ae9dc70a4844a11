#!/usr/bin/env bash
# Builds (once) the throwaway Debian 12 guest the systemd-vm test boots: a debootstrap minbase
# root filesystem with systemd and the libraries flightd's package depends on, Debian's kernel
# and its modules, a busybox initramfs that loads virtio and ext4 and switches to /dev/vda, and a
# test target that runs the share's guest script once the system is up.
# Usage: build-image.sh CACHE_DIR. Prints nothing but progress; leaves in CACHE_DIR/<key>/:
#   disk.ext4  vmlinuz  initrd.cpio.gz
# The key is a hash of this script and of the guest's units, so a change rebuilds and an
# unchanged cache is reused across runs (and across CI runs on the same machine).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cache=$1
suite=bookworm
# Runtime libraries of the flightd package (its shlibdeps), so that `dpkg -i` in the guest,
# which has no network, finds every dependency.
# libceres3: flight-fit (in the package) links Ceres; debootstrap brings its own dependencies.
guest_packages=systemd-sysv,udev,dbus,kmod,procps,passwd,libfastrtps2.9,libfastcdr1,libyaml-cpp0.7,libspdlog1.10,libfmt9,libsystemd0,libzstd1,liblz4-1,libstdc++6,libceres3

key=$(cat "$0" "$here"/guest/* | sha256sum | cut -c1-16)
out="$cache/$key"
if [ -f "$out/done" ]; then
  echo "build-image: cached guest image $out"
  exit 0
fi
for tool in debootstrap mkfs.ext4 cpio busybox apt-get dpkg-deb; do
  command -v "$tool" > /dev/null || { echo "build-image: $tool is missing (deploy/install-deps.sh installs it)" >&2; exit 77; }
done
[ "$(id -u)" -eq 0 ] || { echo "build-image: debootstrap needs root" >&2; exit 77; }

t0=$(date +%s)
# Older images (another key) are of no further use: one guest image on disk at a time.
for old in "$cache"/*/done; do
  [ -e "$old" ] && rm -rf "$(dirname "$old")"
done
rm -rf "$out" && mkdir -p "$out"
work="$out/work"
root="$work/root"
mkdir -p "$work"

echo "build-image: debootstrap $suite (minbase) ..."
debootstrap --variant=minbase --include="$guest_packages" "$suite" "$root" > "$work/debootstrap.log" 2>&1 \
  || { tail -20 "$work/debootstrap.log" >&2; exit 1; }
t1=$(date +%s)

# Debian's kernel, unpacked rather than installed: neither the host nor the guest needs its
# postinst (initramfs-tools, bootloader hooks).
kpkg=$(apt-cache depends linux-image-amd64 2> /dev/null | awk '/Depends: linux-image-/ {print $2; exit}')
if [ -z "$kpkg" ]; then
  apt-get update -qq
  kpkg=$(apt-cache depends linux-image-amd64 | awk '/Depends: linux-image-/ {print $2; exit}')
fi
echo "build-image: kernel $kpkg ..."
(cd "$work" && apt-get download "$kpkg" > /dev/null 2>&1) || { echo "build-image: cannot download $kpkg" >&2; exit 1; }
mkdir -p "$work/kernel" && dpkg-deb -x "$work"/"$kpkg"_*.deb "$work/kernel"
kver=$(ls "$work/kernel/lib/modules")
cp "$work/kernel/boot/vmlinuz-$kver" "$out/vmlinuz"
# Merged /usr: the guest's /lib is a symlink to usr/lib, so the modules go to the real folder.
mkdir -p "$root/usr/lib/modules"
cp -a "$work/kernel/lib/modules/$kver" "$root/usr/lib/modules/"
chroot "$root" depmod "$kver"

echo "build-image: configuring the guest ..."
echo flight-vm > "$root/etc/hostname"
printf '/dev/vda / ext4 rw,noatime 0 1\n' > "$root/etc/fstab"
passwd_file="$root/etc/shadow"; sed -i 's/^root:[^:]*:/root::/' "$passwd_file"
# Nothing in the guest waits for a login or a timer; networking is loopback only (DDS needs it up:
# systemd brings lo up by itself).
for u in getty@tty1.service serial-getty@ttyS0.service console-getty.service getty.target \
         apt-daily.timer apt-daily-upgrade.timer dpkg-db-backup.timer e2scrub_all.timer fstrim.timer \
         systemd-timesyncd.service systemd-networkd-wait-online.service; do
  ln -sf /dev/null "$root/etc/systemd/system/$u"
done
install -m 0644 "$here"/guest/flight-vm-test.target "$here"/guest/flight-vm-test.service "$root/etc/systemd/system/"
install -m 0644 "$here"/guest/mnt-share.mount "$root/etc/systemd/system/"
mkdir -p "$root/mnt/share"
printf '9p\n9pnet_virtio\n' > "$root/etc/modules-load.d/9p.conf"
# journald to the serial console too, so that a failing boot can be read from the host's log.
mkdir -p "$root/etc/systemd/journald.conf.d"
printf '[Journal]\nForwardToConsole=yes\nMaxLevelConsole=info\nStorage=volatile\n' > "$root/etc/systemd/journald.conf.d/console.conf"
rm -rf "$root/var/cache/apt/archives/"*.deb "$root/var/lib/apt/lists/"*

echo "build-image: initramfs ..."
init="$work/initramfs"
mkdir -p "$init"/{bin,dev,proc,sys,newroot,modules}
cp "$(command -v busybox)" "$init/bin/busybox"
# virtio, the PCI transport, the block driver and ext4 with everything they depend on, in the
# order modules.dep gives (a module's dependencies are listed after it: load them first).
deps="$root/usr/lib/modules/$kver/modules.dep"
want="virtio_pci virtio_blk ext4 crc32c_generic"
order=()
add_module() {
  local rel line m
  line=$(grep -E "(^|/)$1\.ko(\.[a-z]+)?:" "$deps" || true)
  [ -n "$line" ] || return 0
  rel=${line%%:*}
  for m in $(echo "${line#*:}" | tr ' ' '\n' | tac); do
    add_module "$(basename "${m%%.ko*}")"
  done
  for m in "${order[@]}"; do [ "$m" = "$rel" ] && return 0; done
  order+=("$rel")
}
for m in $want; do add_module "$m"; done
: > "$init/modules/order"
for rel in "${order[@]}"; do
  cp "$root/usr/lib/modules/$kver/$rel" "$init/modules/"
  echo "$(basename "$rel")" >> "$init/modules/order"
done
install -m 0755 "$here/initramfs-init" "$init/init"
(cd "$init" && find . | cpio -o -H newc --quiet | gzip -1) > "$out/initrd.cpio.gz"

echo "build-image: disk image ..."
mkfs.ext4 -q -L flightroot -d "$root" "$out/disk.ext4" 2G
t2=$(date +%s)
rm -rf "$work"
echo "kernel=$kver debootstrap_s=$((t1 - t0)) total_s=$((t2 - t0))" > "$out/done"
echo "build-image: done in $((t2 - t0)) s ($out)"
