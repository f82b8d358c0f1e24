#!/usr/bin/env bash
# The main job: build lidarwx and its daemon, prepare a recording with simulated weather
# segments (clear -> fog -> rain -> clear), run lidarwxd on it over UDP exactly as in a
# vehicle, and print the weather status timeline decoded from the CAN log with the DBC.
# Usage: tools/scripts/demo.sh [--speed X]   (default 2: the 10.5 s recording replays in ~5 s)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
speed=2
[[ ${1:-} == --speed && -n ${2:-} ]] && speed="$2"

tools/scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target lidarwx lidarwxd -j "$(nproc)" >/dev/null
bin=build/release/tools
start_s=$(date +%s.%N)

work="$(mktemp -d)"
trap 'kill "${daemon_pid:-}" 2>/dev/null || true; rm -rf "$work"' EXIT

# A ray-cast empty road (docs/scenes.md) rather than the bundled 0.5 s real recording:
# long enough for the hysteresis (enter 3 frames, switch 10, leave 30) to show.
echo "Preparing a recording: empty road, dual return, 10 Hz (docs/simulation.md):"
segments=("clear:15:--clear" "fog:25:--fog 40" "rain:25:--rain 25" "clear:40:--clear")
parts=()
seed=1
for s in "${segments[@]}"; do
  IFS=: read -r name frames weather <<<"$s"
  out="$work/$seed-$name.pcap"
  # shellcheck disable=SC2086
  "$bin/lidarwx" simulate --scene empty_road --frames "$frames" $weather --return-mode dual \
    --seed "$seed" --out "$out" >/dev/null 2>&1
  parts+=("$out")
  seed=$((seed + 1))
done
/usr/bin/python3 tools/scripts/pcap_concat.py --out "$work/weather.pcap" "${parts[@]}" |
  awk -v sp="$speed" '{ n = split($2, p, "/"); sub(/^[0-9]+-/, "", p[n]); sub(/\.pcap$/, "", p[n]);
    printf "  %-5s  recording %5.2f .. %5.2f s  (replayed at speed %s: %5.2f .. %5.2f s)\n",
    p[n], $3, $4, sp, $3 / sp, $4 / sp }'

echo
echo "Running: lidarwxd --udp 127.0.0.1:0 --candump-log can.log, replay at speed $speed"
"$bin/lidarwxd" --udp 127.0.0.1:0 --candump-log "$work/can.log" --quiet 2>"$work/daemon.err" &
daemon_pid=$!
port=""
for _ in $(seq 100); do
  port="$(sed -n 's/.*listening on [0-9.]*:\([0-9]*\).*/\1/p' "$work/daemon.err")"
  [[ -n $port ]] && break
  sleep 0.05
done
[[ -n $port ]] || { cat "$work/daemon.err"; exit 1; }
t0=$(date +%s.%N)
"$bin/lidarwx" replay "$work/weather.pcap" --to "127.0.0.1:$port" --speed "$speed" 2>&1 |
  sed -n 's/^replay: sent/  replay: sent/p'
sleep 0.8  # the sensor time-out after the end of the stream
kill -TERM "$daemon_pid"
wait "$daemon_pid" || true
daemon_pid=""

echo
echo "Weather status on CAN (0x5A0 LidarWxStatus, decoded with docs/lidarwx.dbc; time from"
echo "the replay start; one line per change):"
echo
/usr/bin/python3 tools/scripts/can_timeline.py "$work/can.log" --t0 "$t0"
echo
echo "The hysteresis (docs/can.md) shapes the delays: Init (no weather) until 3 frames agree on a"
echo "first class, clear -> fog after 3 frames, fog -> rain after 10, rain -> clear after 30"
echo "(one frame = 0.1 s of recording, $(awk -v s="$speed" 'BEGIN { print 0.1 / s }') s at speed $speed),"
echo "and the status goes out at each frame end (at most every 50 ms). SensorTimeout: no packet for 500 ms after the end."
echo
echo "Daemon counters at exit:"
grep -E '^lidarwxd: (udp|task|executive):' "$work/daemon.err" | cut -c1-150 | sed 's/^/  /'
printf '\nDemo run took %.1f s after the build. Daemon: docs/daemon.md; CAN contract: docs/can.md.\n' \
  "$(awk -v a="$start_s" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')"
