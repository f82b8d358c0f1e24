#!/usr/bin/env bash
# CPU use of lidarwxd at the dual-return rate: a simulated 10 s dual-return recording
# (~1508 packets/s) replayed over loopback into the daemon (release build, candump log to
# a file); utime + stime from /proc/PID/stat over the replay, as percent of one core.
# Usage: tools/scripts/bench-daemon.sh [SECONDS]   (default 10)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
seconds="${1:-10}"
cmake --preset release >/dev/null
cmake --build --preset release --target lidarwx lidarwxd -j "$(nproc)" >/dev/null
bin=build/release/tools
work="$(mktemp -d)"
trap 'kill "${pid:-}" 2>/dev/null || true; rm -rf "$work"' EXIT
"$bin/lidarwx" simulate --scene empty_road --frames "$((seconds * 10))" --fog 50 \
  --return-mode dual --out "$work/dual.pcap" >/dev/null 2>&1
"$bin/lidarwxd" --udp 127.0.0.1:0 --candump-log "$work/can.log" --quiet 2>"$work/err" &
pid=$!
port=""
for _ in $(seq 100); do
  port="$(sed -n 's/.*listening on [0-9.]*:\([0-9]*\).*/\1/p' "$work/err")"
  [[ -n $port ]] && break
  sleep 0.05
done
[[ -n $port ]] || { cat "$work/err"; exit 1; }
ticks() { awk '{ print $14 + $15 }' "/proc/$pid/stat"; }  # utime + stime, clock ticks
hz=$(getconf CLK_TCK)
c0=$(ticks); t0=$(date +%s.%N)
"$bin/lidarwx" replay "$work/dual.pcap" --to "127.0.0.1:$port" 2>"$work/replay"
c1=$(ticks); t1=$(date +%s.%N)
kill -TERM "$pid"; wait "$pid" || true; pid=""
rate=$(sed -n 's/.* at speed 1 in [0-9.]* s: \([0-9.]*\) packets\/s achieved.*/\1/p' "$work/replay")
awk -v c0="$c0" -v c1="$c1" -v t0="$t0" -v t1="$t1" -v hz="$hz" -v rate="$rate" 'BEGIN {
  cpu = (c1 - c0) / hz; wall = t1 - t0
  printf "lidarwxd CPU: %.2f s user+system over %.2f s wall at %s packets/s: %.1f %% of one core\n",
         cpu, wall, rate, 100 * cpu / wall }'
grep -E '^lidarwxd: (task|executive):' "$work/err" | cut -c1-200
