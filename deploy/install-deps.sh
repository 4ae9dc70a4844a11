#!/usr/bin/env bash
# Installs everything flightd needs to build, test and benchmark, from Debian 12's own archive.
# Idempotent: running it again only re-checks. Needs root (apt-get); no other download source.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git ca-certificates
  # libraries
  libeigen3-dev libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libceres-dev libzstd-dev liblz4-dev libsystemd-dev zlib1g-dev
  # measurement
  rt-tests stress-ng procps
  # bench/net/path_loss.sh draws its plot with the standard library only
  python3
  # packaging and the systemd-vm test (tests/systemd/vm: a Debian guest under qemu without KVM;
  # its kernel is fetched there with apt-get download, not installed on this machine)
  dpkg-dev debootstrap qemu-system-x86 busybox-static cpio e2fsprogs
  # the socketcan-vm test (tests/can/vm: a busybox guest with the CAN modules of Debian's kernel,
  # which depmod indexes) and the CAN frame fuzz target (clang with libFuzzer)
  can-utils kmod clang libclang-rt-14-dev
  # DDS-Security's keys and signed permissions (deploy/security/make-keys.sh)
  openssl
  # tests/link/netns_formation.sh: each vehicle in a network namespace of its own (ip netns, veth)
  iproute2
)
# The recorder's external-reader test runs node with @mcap/core (npm installs it into the build
# tree). Only when missing: a node installed another way already brings its own npm.
command -v node > /dev/null || packages+=(nodejs)
command -v npm > /dev/null || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages (${missing[*]}); run this script as root" >&2
  exit 1
fi

echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
