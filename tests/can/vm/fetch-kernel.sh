#!/usr/bin/env bash
# Fetches (once) Debian's kernel and the modules a SocketCAN guest needs: can, can-raw, can-dev
# and vcan with whatever they depend on. The package is downloaded and unpacked, not installed.
# Usage: fetch-kernel.sh CACHE_DIR. Leaves CACHE_DIR/<key>/{vmlinuz,modules/*.ko,modules/order}.
# Exit 77 when it cannot run here (no apt-get or dpkg-deb).
set -euo pipefail
cache=$1
key=$(sha256sum "$0" | cut -c1-16)
out="$cache/$key"
if [ -f "$out/done" ]; then
  echo "fetch-kernel: cached $(cat "$out/done")"
  exit 0
fi
for tool in apt-get apt-cache dpkg-deb depmod; do
  command -v "$tool" > /dev/null || { echo "fetch-kernel: $tool is missing" >&2; exit 77; }
done
for old in "$cache"/*/done; do [ -e "$old" ] && rm -rf "$(dirname "$old")"; done
rm -rf "$out" && mkdir -p "$out/modules"
work=$(mktemp -d "$cache/work.XXXXXX")
trap 'rm -rf "$work"' EXIT
kpkg=$(apt-cache depends linux-image-amd64 2> /dev/null | awk '/Depends: linux-image-/ {print $2; exit}')
if [ -z "$kpkg" ]; then
  apt-get update -qq
  kpkg=$(apt-cache depends linux-image-amd64 | awk '/Depends: linux-image-/ {print $2; exit}')
fi
echo "fetch-kernel: $kpkg ..."
(cd "$work" && apt-get download "$kpkg" > /dev/null 2>&1) || { echo "fetch-kernel: cannot download $kpkg" >&2; exit 1; }
dpkg-deb -x "$work"/"$kpkg"_*.deb "$work/k"
kver=$(ls "$work/k/lib/modules")
cp "$work/k/boot/vmlinuz-$kver" "$out/vmlinuz"
# The package carries no modules.dep (its postinst would make one): make it here.
depmod -b "$work/k" "$kver"
deps="$work/k/lib/modules/$kver/modules.dep"
order=()
add_module() {  # a module after everything it depends on (modules.dep lists those after it)
  local line rel m
  line=$(grep -E "(^|/)$1\.ko(\.[a-z]+)?:" "$deps" || true)
  [ -n "$line" ] || { echo "fetch-kernel: no module $1 in $kver" >&2; exit 1; }
  rel=${line%%:*}
  for m in $(echo "${line#*:}" | tr ' ' '\n' | tac); do add_module "$(basename "${m%%.ko*}")"; done
  for m in "${order[@]}"; do [ "$m" = "$rel" ] && return 0; done
  order+=("$rel")
}
for m in can can-raw can-dev vcan; do add_module "$m"; done
: > "$out/modules/order"
for rel in "${order[@]}"; do
  cp "$work/k/lib/modules/$kver/$rel" "$out/modules/"
  basename "$rel" >> "$out/modules/order"
done
echo "kernel=$kver modules=$(tr '\n' ' ' < "$out/modules/order")" > "$out/done"
echo "fetch-kernel: $(cat "$out/done")"
