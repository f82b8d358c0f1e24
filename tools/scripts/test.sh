#!/usr/bin/env bash
# The test job: installs what it needs, then
#  1. host build (warnings are errors on device code; clang-tidy on the device code as it
#     compiles) and every test with ctest, cppcheck and the clang-format check among them;
#  2. every test again in a build under AddressSanitizer and UBSan (preset asan);
#  3. libFuzzer runs of every parser of outside bytes under ASan and UBSan;
#  4. cross builds: Cortex-M7 footprint and golden replay on qemu-system-arm (mps2-an500),
#     aarch64 unit tests and golden replay under qemu-user;
#  5. speed and size numbers: callgrind instructions per packet.
# Usage: tools/scripts/test.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"

tools/scripts/install-deps.sh --cross

echo "== host build and tests =="
cmake --preset dev
cmake --build --preset dev -j "$(nproc)"
ctest --preset dev

echo
echo "== every test under ASan and UBSan (docs/quality.md) =="
cmake --preset asan
cmake --build --preset asan -j "$(nproc)"
ctest --preset asan

echo
echo "== fuzzing with ASan and UBSan =="
tools/scripts/fuzz.sh 30

echo
tools/scripts/cross-check.sh

echo
echo "== instructions per packet (callgrind) =="
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" >/dev/null
tools/scripts/callgrind-per-packet.sh build/release

echo
echo "== simulation speed (multiples of real time, one core) =="
build/release/bench/lidarwx_bench_simulation

echo
echo "== daemon cycle: CyclicTask::step duration, packet-to-CAN latency, daemon CPU =="
build/release/bench/lidarwx_bench_cyclic_task 20
build/release/bench/lidarwx_bench_cyclic_task 10 dense_roi
build/release/bench/lidarwx_bench_cyclic_task 20 dense_full frame_sync
tools/scripts/bench-daemon.sh 10
