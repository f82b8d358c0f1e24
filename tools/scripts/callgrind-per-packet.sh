#!/usr/bin/env bash
# Instructions per packet of SensorPipeline::process_datagram() (decode + ROI accumulation,
# no point buffer) under callgrind, per benchmark case (docs/performance.md).
#
#   tools/scripts/callgrind-per-packet.sh [BUILD_DIR]      default: build/release of this checkout
#
# Sets: `real` (tests/data/einride_strongest_400pkts.bin, or env LIDARWX_RECORDING),
# `dense_full`, `dense_roi` (bench/bench_cases.cpp) and `fog_dual`: simulated fog, MOR 30 m,
# dual return, made by BUILD_DIR/tools/lidarwx (skipped, saying so, when it is not built).
#
# Builds nothing: BUILD_DIR must hold bench/lidarwx_callgrind_packets, e.g.
#   cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release
#   cmake --build build/release --target lidarwx_callgrind_packets
#
# Each case runs twice, with N1 and N2 packets (env LIDARWX_CG_N1 / LIDARWX_CG_N2, default
# 400 and 1200: one and three passes over each 400-packet set), and
#   instructions per packet = (Ir(N2) - Ir(N1)) / (N2 - N1),
# which cancels start-up, set-up (both runs prepare the same N2 packets) and the
# instrumentation toggles. The goals of issue 15 (real 5,000, dense_full 2,500, dense_roi
# 14,000 per packet) are reported, not enforced: the script exits 0 when every measurement
# ran, non-zero only when it could not measure (no valgrind, no binary, a run failed).
# Takes about 5 s.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build_dir="${1:-${repo_root}/build/release}"
binary="${build_dir}/bench/lidarwx_callgrind_packets"
n1="${LIDARWX_CG_N1:-400}"
n2="${LIDARWX_CG_N2:-1200}"

if ! command -v valgrind >/dev/null 2>&1; then
  echo "callgrind-per-packet: valgrind is not installed" >&2
  exit 1
fi
if [[ ! -x "${binary}" ]]; then
  echo "callgrind-per-packet: ${binary} not found; build the target lidarwx_callgrind_packets" >&2
  exit 1
fi
if ! [[ "${n1}" =~ ^[0-9]+$ && "${n2}" =~ ^[0-9]+$ ]] || (( n2 <= n1 )); then
  echo "callgrind-per-packet: need integers N2 > N1 (got N1=${n1}, N2=${n2})" >&2
  exit 1
fi

work="$(mktemp -d)"
trap 'rm -rf "${work}"' EXIT

# With client requests only the packet loop is instrumented; without them (no
# valgrind/callgrind.h at build time) the whole process is, and the difference still holds.
instr_flags=()
if [[ "$("${binary}" --client-requests)" == "1" ]]; then
  instr_flags=(--instr-atstart=no)
fi

# The weather the library exists for: simulated fog (MOR 30 m, dual return, empty road,
# seed 1) from this build's own simulator, as raw payloads for the driver's `real` case.
# Skipped (with the reason) when the build has no tools/lidarwx.
fog_bin=""
lidarwx_cli="${build_dir}/tools/lidarwx"
if [[ -x "${lidarwx_cli}" ]] &&
   "${lidarwx_cli}" simulate --scene empty_road --frames 3 --fog 30 --return-mode dual --seed 1 \
     --out "${work}/fog.pcap" >/dev/null 2>&1 &&
   /usr/bin/python3 - "${work}/fog.pcap" "${work}/fog.bin" <<'PY'
import struct, sys
data = open(sys.argv[1], "rb").read()
if struct.unpack("<I", data[20:24])[0] != 1:  # LINKTYPE_ETHERNET, as the simulator writes
    sys.exit(1)
out, off = bytearray(), 24
while off + 16 <= len(data):
    incl = struct.unpack("<I", data[off + 8:off + 12])[0]
    frame = data[off + 16:off + 16 + incl]
    off += 16 + incl
    ip = 14 + (frame[14] & 0x0F) * 4 if len(frame) > 14 else len(frame)
    if len(frame) - ip - 8 == 1206:  # UDP payload of a data packet
        out += frame[ip + 8:]
open(sys.argv[2], "wb").write(out)
sys.exit(0 if out else 1)
PY
then
  fog_bin="${work}/fog.bin"
fi

# Prints the total Ir of one run. Case `fog_dual` is the driver's `real` case on fog_bin.
run_ir() {
  local case_name="$1" packets="$2"
  local out="${work}/callgrind.${case_name}.${packets}"
  local driver_case="${case_name}" recording="${LIDARWX_RECORDING:-}"
  if [[ "${case_name}" == "fog_dual" ]]; then
    driver_case="real"
    recording="${fog_bin}"
  fi
  if ! LIDARWX_RECORDING="${recording}" valgrind --tool=callgrind \
       ${instr_flags[@]+"${instr_flags[@]}"} --callgrind-out-file="${out}" \
       "${binary}" "${driver_case}" "${packets}" "${n2}" >"${out}.stdout" 2>"${out}.stderr"; then
    echo "callgrind-per-packet: run ${case_name} ${packets} failed:" >&2
    cat "${out}.stderr" >&2
    return 1
  fi
  # "totals:" holds the Ir total of the dump; "summary:" is 0 with --instr-atstart=no on
  # valgrind 3.19, so take the larger of the two.
  local ir
  ir="$(awk '/^(summary|totals):/ { if ($2 + 0 > best + 0) best = $2; seen = 1 }
             END { if (seen) print best + 0 }' "${out}")"
  if [[ -z "${ir}" ]]; then
    echo "callgrind-per-packet: no Ir total in ${out}" >&2
    return 1
  fi
  echo "${ir}"
}

# A field (returns_per_packet, roi_returns_per_packet) of the driver's report of a run.
field_of() {
  sed -n "s/.* $3=\\([0-9.]*\\).*/\\1/p" "${work}/callgrind.$1.$2.stdout"
}

echo "callgrind instructions per packet: process_datagram(), no point buffer"
echo "binary: ${binary}"
echo "N1=${n1} N2=${n2} packets, Ir/packet = (Ir(N2) - Ir(N1)) / (N2 - N1)"
echo
printf '%-12s %13s %13s %10s %8s %8s %10s  %s\n' case "Ir(N1)" "Ir(N2)" Ir/packet returns "in ROI" Ir/return "goal (issue 15)"
cases=(floor real dense_full dense_roi)
if [[ -n "${fog_bin}" ]]; then
  cases+=(fog_dual)
fi
for case_name in "${cases[@]}"; do
  ir1="$(run_ir "${case_name}" "${n1}")"
  ir2="$(run_ir "${case_name}" "${n2}")"
  returns="$(field_of "${case_name}" "${n2}" returns_per_packet)"
  roi="$(field_of "${case_name}" "${n2}" roi_returns_per_packet)"
  awk -v c="${case_name}" -v a="${ir1}" -v b="${ir2}" -v n1="${n1}" -v n2="${n2}" \
      -v r="${returns}" -v roi="${roi}" 'BEGIN {
    per = (b - a) / (n2 - n1)
    goal = c == "real" ? 5000 : c == "dense_full" ? 2500 : c == "dense_roi" ? 14000 : 0
    verdict = "-"
    if (goal > 0) {
      verdict = per <= goal ? sprintf("meets <= %d", goal) : sprintf("exceeds %d (%.1fx)", goal, per / goal)
    }
    per_return = (c == "floor" || r == 0) ? "-" : sprintf("%.1f", per / r)
    if (c == "floor") { r = "-"; roi = "-" }
    printf "%-12s %13.0f %13.0f %10.1f %8s %8s %10s  %s\n", c, a, b, per, r, roi, per_return, verdict
  }'
done
if [[ -z "${fog_bin}" ]]; then
  echo "fog_dual: skipped (no ${lidarwx_cli}, or its simulation failed)"
fi
