#!/usr/bin/env bash
# The main job: build lidarwx and run a bundled real VLP-16 recording through the real
# pipeline, printing the per-frame ROI weather features.
# Usage: tools/demo.sh [RECORDING]   (default: tests/data/einride_strongest_400pkts.bin)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

tools/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target lidarwx -j "$(nproc)" >/dev/null

recording="${1:-tests/data/einride_strongest_400pkts.bin}"
echo "Recording: $recording (real clear-weather VLP-16 data, see tests/data/NOTICE)"
echo "Region of interest: 0 <= x <= 20 m, |y| <= 1.5 m; one row per revolution."
echo
# A readable subset of the columns; the CSV has all of them.
show() {
  build/release/tools/lidarwx features "$1" --format csv 2>/dev/null | awk -F, '
  NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i
            printf "%5s %17s %8s %7s %7s %9s %9s %9s %9s %8s %8s %8s\n", "frame", "start_time_s",
                   "complete", "N1", "N2", "mean_r1_m", "mean_r_m", "mean_int", "var_int",
                   "eig_x", "eig_y", "eig_z"; next }
  { printf "%5s %17s %8s %7s %7s %9.3f %9.3f %9.2f %9.2f %8.4f %8.4f %8.4f\n", $col["frame"],
           $col["start_time"], ($col["complete"] == 1 ? "yes" : "no"), $col["n_echo1"],
           $col["n_echo2"], $col["mean_r_echo1"], $col["mean_r"], $col["mean_intensity"],
           $col["var_intensity"], $col["eig_x"], $col["eig_y"], $col["eig_z"] }'
}
show "$recording"
echo
echo "Frames marked 'no' are the partial first and last revolutions of the recording."

# The same recording with simulated fog (MOR 30 m) as a dual-return stream.
foggy="$(mktemp -d)/fog30.pcap"
build/release/tools/lidarwx simulate --in "$recording" --fog 30 --seed 1 --out "$foggy" 2>/dev/null
echo
echo "The same recording in simulated fog, MOR 30 m, dual return (docs/simulation.md):"
echo
show "$foggy"
echo
echo "In fog: more near returns (N1, N2: fog backscatter in front of the near structure),"
echo "a lower mean intensity, and a lower intensity variance, as the paper saw in its fog chamber."
rm -rf "$(dirname "$foggy")"
echo
echo "Full table with all 16 features: build/release/tools/lidarwx features $recording --format csv"
