#!/usr/bin/env bash
# Regenerates the simulated golden streams of the replay tests (firmware_shim/qemu_replay/,
# tests/data/NOTICE) with the host CLI: same inputs and seeds, same bytes.
#   strongest_fog: fog (MOR 40 m) on the real clear recording einride_strongest_400pkts.bin
#   dual_clear, dual_rain: the generated inner_city scene, 5 revolutions at 1200 rpm
#     (75 dual-return packets a revolution, so the files stay small), clear and 30 mm/h
# Usage: tools/scripts/m7-golden-streams.sh [path/to/lidarwx]   (default: build/dev, then
#        build/release). Then regenerate the expected outputs (README, "Golden replay").
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cli="${1:-}"
if [[ -z "$cli" ]]; then
  for c in "$root/build/dev/tools/lidarwx" "$root/build/release/tools/lidarwx"; do
    if [[ -x "$c" ]]; then cli="$c"; break; fi
  done
fi
if [[ -z "$cli" || ! -x "$cli" ]]; then
  echo "m7-golden-streams: no lidarwx CLI (build the dev preset first, or pass its path)" >&2
  exit 1
fi
out="$root/tests/data/m7"
mkdir -p "$out"
"$cli" simulate --in "$root/tests/data/einride_strongest_400pkts.bin" --fog 40 \
  --return-mode strongest --seed 1 --out "$out/strongest_fog.pcap"
"$cli" simulate --scene inner_city --frames 5 --rpm 1200 --clear --return-mode dual --seed 1 \
  --out "$out/dual_clear.pcap"
"$cli" simulate --scene inner_city --frames 5 --rpm 1200 --rain 30 --return-mode dual --seed 1 \
  --out "$out/dual_rain.pcap"
ls -l "$out"/*.pcap
