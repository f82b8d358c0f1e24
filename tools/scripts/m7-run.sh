#!/usr/bin/env bash
# Builds the Cortex-M7 replay images (build/arm-m7, preset arm-m7: MinSizeRel) and runs each
# under QEMU's mps2-an500 with -icount shift=0 (one instruction per ns of virtual time),
# printing per golden stream the instructions per packet the image counted with its timer,
# the painted stack's use and the image's size. The golden comparison is ctest's
# (cd build/arm-m7 && ctest); this script shows the numbers.
# Usage: tools/scripts/m7-run.sh [stream ...]   (default: all; names as in tests/data/m7/)
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
jobs="$(nproc 2>/dev/null || echo 2)"
for tool in arm-none-eabi-g++ arm-none-eabi-size qemu-system-arm; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "m7-run: error: '$tool' not found (tools/scripts/install-deps.sh --cross)" >&2
    exit 1
  fi
done
python_arg=()
if [[ -x /usr/bin/python3 ]]; then
  python_arg=(-DPython3_EXECUTABLE=/usr/bin/python3)
fi
cmake -S . -B build/arm-m7 -DCMAKE_TOOLCHAIN_FILE="$root/toolchains/arm-none-eabi.cmake" \
  -DCMAKE_BUILD_TYPE=MinSizeRel "${python_arg[@]}" >/dev/null
cmake --build build/arm-m7 -j "$jobs" >/dev/null

streams=("$@")
if [[ ${#streams[@]} -eq 0 ]]; then
  streams=(strongest_clear strongest_fog dual_clear dual_rain)
fi
out=build/arm-m7/firmware_shim/qemu_replay
for s in "${streams[@]}"; do
  image="$out/lidarwx_m7_qemu_replay_$s.elf"
  if [[ ! -f "$image" ]]; then
    echo "m7-run: no image for stream '$s' ($image)" >&2
    exit 1
  fi
  echo "== $s =="
  arm-none-eabi-size "$image" | sed 's/^/  /'
  timeout 300 qemu-system-arm -M mps2-an500 -nographic -monitor none -serial none \
    -chardev stdio,id=semihosting \
    -semihosting-config enable=on,target=native,chardev=semihosting \
    -icount shift=0 -kernel "$image" | grep '^measure:' | sed 's/^measure: /  /'
done
