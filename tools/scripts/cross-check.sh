#!/usr/bin/env bash
# Cross builds: (a) bare-metal Cortex-M7 device library + firmware shim, with the linked
# image's footprint, and the golden replay images run on QEMU's mps2-an500 through ctest
# (output compared byte for byte with tests/data/m7/); (b) aarch64 Linux, unit tests and
# the same golden replay run under qemu-user through ctest.
# Needs the cross toolchains, qemu-user and qemu-system-arm already installed (this script
# installs nothing).
# Usage: tools/scripts/cross-check.sh   (from anywhere; build dirs are under the repo's build/)
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
jobs="$(nproc 2>/dev/null || echo 2)"

for tool in arm-none-eabi-g++ arm-none-eabi-size aarch64-linux-gnu-g++ qemu-system-arm; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "cross-check: error: '$tool' not found on PATH (install the cross toolchains first)" >&2
    exit 1
  fi
done
# The aarch64 toolchain file names this exact path as the ctest emulator.
if [[ ! -x /usr/bin/qemu-aarch64 ]]; then
  echo "cross-check: error: /usr/bin/qemu-aarch64 not found (install qemu-user)" >&2
  exit 1
fi

# The device-code check runs python at build time; prefer the system interpreter.
python_arg=()
if [[ -x /usr/bin/python3 ]]; then
  python_arg=(-DPython3_EXECUTABLE=/usr/bin/python3)
fi

echo "== arm-none-eabi (Cortex-M7): configure and build =="
cmake -S . -B build/arm-m7 -DCMAKE_TOOLCHAIN_FILE="$root/toolchains/arm-none-eabi.cmake" \
  -DCMAKE_BUILD_TYPE=MinSizeRel "${python_arg[@]}"
cmake --build build/arm-m7 -j "$jobs"
# Sized here as well as in the image's POST_BUILD step, which runs only on a relink.
arm_out=build/arm-m7/firmware_shim
echo
echo "== Cortex-M7 footprint (bytes; flash = text + data, RAM = data + bss) =="
echo "-- whole task with the shipped strongest model, linked, --gc-sections (startup and newlib-nano included):"
arm-none-eabi-size "$arm_out/lidarwx_m7_image.elf"
echo "-- sensor pipeline alone (lidarwx_c.h), linked, --gc-sections:"
arm-none-eabi-size "$arm_out/lidarwx_m7_pipeline_image.elf"
echo "-- static libraries, unlinked (every object, before --gc-sections):"
arm-none-eabi-size --totals "$arm_out/liblidarwx_firmware_shim.a" build/arm-m7/liblidarwx.a
echo
echo "== Cortex-M7 worst-case stack of the C task API (call graph of -fcallgraph-info=su; goal 2 KiB) =="
python3_bin=python3
[[ -x /usr/bin/python3 ]] && python3_bin=/usr/bin/python3
"$python3_bin" tools/scripts/stack_bound.py build/arm-m7 --limit 2048
echo "-- the example image's main (firmware_shim/m7_example.cpp) over the whole task:"
objs=(build/arm-m7/CMakeFiles/lidarwx_device.dir
      build/arm-m7/firmware_shim/CMakeFiles/lidarwx_firmware_shim.dir)
"$python3_bin" tools/scripts/stack_bound.py "${objs[@]}" \
  build/arm-m7/firmware_shim/CMakeFiles/lidarwx_m7_image.dir --root main --limit 2048
echo "-- the QEMU replay image's main (its painted-stack high-water mark follows; the bound must be above it):"
"$python3_bin" tools/scripts/stack_bound.py "${objs[@]}" \
  build/arm-m7/firmware_shim/qemu_replay/CMakeFiles/lidarwx_replay_driver.dir --root main
echo

echo "== Cortex-M7 golden replay on QEMU mps2-an500 (-icount shift=0) =="
# Each image's output against tests/data/m7/<stream>.expected.txt; -V shows the images'
# "measure:" lines (instructions per packet, stack high-water mark), left out of the comparison.
replay_log=build/arm-m7/replay-ctest.log
# (replay_golden_reports_differences_qemu_m7, which must see a difference, runs on its own.)
if (cd build/arm-m7 && ctest -V --no-tests=error -R '^replay_golden_' -E 'reports_differences' \
      -j "$jobs" && ctest --output-on-failure --no-tests=error -R 'reports_differences') \
    >"$replay_log" 2>&1; then
  grep -E '^[0-9]+: (measure: (stream|instructions|max|stack)|compare_output)|tests passed' \
    "$replay_log"
else
  cat "$replay_log"
  echo "cross-check: the Cortex-M7 golden replay failed (log: $replay_log)" >&2
  exit 1
fi
echo

echo "== aarch64-linux-gnu: configure, build, test under qemu =="
cmake -S . -B build/aarch64 -DCMAKE_TOOLCHAIN_FILE="$root/toolchains/aarch64-linux-gnu.cmake" \
  -DCMAKE_BUILD_TYPE=Release -DLIDARWX_BUILD_TESTS=ON "${python_arg[@]}"
cmake --build build/aarch64 -j "$jobs"
# --no-tests=ignore: a tree without tests yet is not a failure; a failing test is.
(cd build/aarch64 && ctest --output-on-failure --no-tests=ignore -j "$jobs")

echo "cross-check: OK"
