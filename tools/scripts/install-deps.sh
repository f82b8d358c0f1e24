#!/usr/bin/env bash
# Installs the Debian 12 packages the project needs, idempotently: nothing is fetched when
# everything is already there. Uses sudo when not run as root.
# Usage: tools/scripts/install-deps.sh [--cross]
#   (--cross adds the Cortex-M7 and aarch64 toolchains)
set -euo pipefail

base=(cmake g++ make pkg-config python3 libpcap-dev libeigen3-dev libcli11-dev
      libgtest-dev googletest libbenchmark-dev valgrind clang libclang-rt-14-dev
      libtomlplusplus-dev python3-matplotlib liblinear-dev libpng-dev python3-canmatrix)
# CAN on the host: candump logs read back with python-can and can-utils (log2asc).
base+=(can-utils python3-can)
# The vcan VM harness (tools/scripts/vm/run-vcan-test.sh): emulator, initramfs shell and packer.
base+=(qemu-system-x86 busybox-static cpio)
# The fault-injection tests (tests/faults/): tcpreplay into lidarwxd over a veth pair
# between two network namespaces (ip netns, iproute2).
base+=(tcpreplay iproute2)
# Static analysis of the device code (clang-tidy in the dev build, ctest static_cppcheck)
# and its layout (ctest format_check, .clang-format).
base+=(clang-tidy cppcheck clang-format)
# qemu-system-arm: the Cortex-M7 replay images on the mps2-an500 machine (cross-check.sh).
cross=(gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib
       g++-aarch64-linux-gnu qemu-user libpcap-dev:arm64 qemu-system-arm)

wanted=("${base[@]}")
with_cross=0
for arg in "$@"; do
  case "$arg" in
    --cross) with_cross=1; wanted+=("${cross[@]}") ;;
    *) echo "install-deps: unknown option '$arg'" >&2; exit 2 ;;
  esac
done

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  sudo_cmd=(sudo)
fi

if [[ $with_cross -eq 1 ]] && ! dpkg --print-foreign-architectures | grep -qx arm64; then
  echo "install-deps: enabling the arm64 architecture for libpcap-dev:arm64"
  "${sudo_cmd[@]}" dpkg --add-architecture arm64
  rm -f /tmp/.lidarwx-apt-updated 2>/dev/null || true
fi

missing=()
for pkg in "${wanted[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#wanted[@]} packages already installed"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
