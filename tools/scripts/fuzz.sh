#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan, UBSan) and runs each for a bounded time, seeded
# with real packets and frames (made here) and the committed corpora in tests/fuzz/corpus/
# (model files, daemon configurations, dataset specs, frames.csv). New inputs go to a
# scratch folder, never into the committed corpus. A crash, sanitizer report or leak fails
# the script.
# Usage: tools/scripts/fuzz.sh [SECONDS_PER_TARGET]   (default 30)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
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

# target, its seed folders (the first one receives what the run finds), maximum input size
targets=(
  "fuzz_datagrams $corpus/datagrams 8000"
  "fuzz_capture_frames $corpus/frames 8000"
  "fuzz_model_file $corpus/model_file:tests/fuzz/corpus/model_file 2600"
  "fuzz_daemon_config $corpus/daemon_config:tests/fuzz/corpus/daemon_config 16384"
  "fuzz_dataset_spec $corpus/dataset_spec:tests/fuzz/corpus/dataset_spec 16384"
  "fuzz_frames_csv $corpus/frames_csv:tests/fuzz/corpus/frames_csv 16384"
)
for entry in "${targets[@]}"; do
  read -r target dirs max_len <<<"$entry"
  IFS=: read -r -a seed_dirs <<<"$dirs"
  mkdir -p "${seed_dirs[0]}"
  echo "== $target: ${seconds}s =="
  log="$corpus/$target.log"
  if ! build/fuzz/tests/fuzz/$target -max_total_time="$seconds" -max_len="$max_len" \
       -print_final_stats=1 -artifact_prefix="$corpus/" "${seed_dirs[@]}" >"$log" 2>&1; then
    tail -n 40 "$log"
    echo "fuzz: $target found a crash (input kept under $corpus only for this run)" >&2
    exit 1
  fi
  grep -E "^stat::(number_of_executed_units|peak_rss_mb)" "$log"
  grep -E "^#[0-9]+.*DONE" "$log" | tail -n 1 || true
done
echo "fuzz: no crash"
