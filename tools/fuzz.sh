#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan, UBSan) and runs each for a bounded time,
# seeded with real packets. A crash, sanitizer report or leak fails the script.
# Usage: tools/fuzz.sh [SECONDS_PER_TARGET]   (default 30)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
seconds="${1:-30}"

cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$(nproc)" >/dev/null

corpus="$(mktemp -d)"
trap 'rm -rf "$corpus"' EXIT
mkdir -p "$corpus/datagrams" "$corpus/frames"
raw=tests/data/einride_strongest_400pkts.bin
for n in 1 2 5; do
  { printf '\x00'; head -c $((1206 * n)) "$raw"; } > "$corpus/datagrams/strongest_$n"
  { printf '\x1b'; head -c $((1206 * n + 100)) "$raw"; } > "$corpus/datagrams/tail_$n"
done
# A few real Ethernet frames from a pcap (24-byte header, 16-byte record headers).
python3 - "$corpus/frames" <<'PY'
import struct, sys, pathlib
data = pathlib.Path("tests/data/veloview_strongest_20hz_first400.pcap").read_bytes()
off, i = 24, 0
while off + 16 <= len(data) and i < 8:
    incl = struct.unpack("<I", data[off + 8:off + 12])[0]
    pathlib.Path(sys.argv[1], f"frame_{i}").write_bytes(data[off + 16:off + 16 + incl])
    off += 16 + incl
    i += 1
PY

for target in fuzz_datagrams fuzz_capture_frames; do
  dir="$corpus/datagrams"
  [[ $target == fuzz_capture_frames ]] && dir="$corpus/frames"
  echo "== $target: ${seconds}s =="
  log="$corpus/$target.log"
  if ! build/fuzz/tests/fuzz/$target -max_total_time="$seconds" -max_len=8000 \
       -print_final_stats=1 -artifact_prefix="$corpus/" "$dir" >"$log" 2>&1; then
    tail -n 40 "$log"
    echo "fuzz: $target found a crash (input kept under $corpus only for this run)" >&2
    exit 1
  fi
  grep -E "^stat::(number_of_executed_units|peak_rss_mb)" "$log"
done
echo "fuzz: no crash"
