#!/usr/bin/python3
"""How much does a frame's classification change when it loses the k packets nearest the
forward direction (the ROI) in every revolution? The measurement behind the default of
StatusTrackerConfig::evidence_max_loss_permille (docs/can.md, "Hysteresis and latency").

Usage: tools/scripts/lossy_frame_eval.py LIDARWX WORKDIR
Simulates the empty road in clear, fog and rain (dual and strongest return), drops k = 1, 2,
4 forward packets per revolution, classifies both with the shipped models (`lidarwx
classify`) and compares the complete frames of the original with the same frames lossy.
"""
import csv
import io
import os
import struct
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pcap_concat  # noqa: E402

PAYLOAD = pcap_concat.PAYLOAD


def block_azimuth(frame, block):
    payload = frame[-PAYLOAD:]
    return struct.unpack("<H", payload[block * 100 + 2:block * 100 + 4])[0]


def distance_to_forward(frame):
    first, last = block_azimuth(frame, 0), block_azimuth(frame, 11)
    middle = (first + ((last - first) % 36000) // 2) % 36000
    return min(middle, 36000 - middle)


def drop_forward(records, k):
    """Per revolution (cut at 180 deg, as the pipeline's default), drop the k packets whose
    middle azimuth is nearest 0 deg."""
    revolutions, current, previous = [], [], None
    for i, (_, frame) in enumerate(records):
        rel = (block_azimuth(frame, 0) - 18000) % 36000
        if previous is not None and rel < previous:
            revolutions.append(current)
            current = []
        current.append(i)
        previous = rel
    revolutions.append(current)
    dropped = set()
    for rev in revolutions:
        dropped.update(sorted(rev, key=lambda i: distance_to_forward(records[i][1]))[:k])
    return [r for i, r in enumerate(records) if i not in dropped]


def classify(lidarwx, path):
    out = subprocess.run([lidarwx, "classify", path], check=True, capture_output=True,
                         text=True).stdout
    # Frames matched by start time (50 ms bins): a lost packet can remove a sliver frame.
    return {round(float(r["start_time"]) * 20): r for r in csv.DictReader(io.StringIO(out))}


def main():
    lidarwx, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    conditions = [("clear", ["--clear"]), ("fog 40 m", ["--fog", "40"]),
                  ("fog 100 m", ["--fog", "100"]), ("rain 25", ["--rain", "25"]),
                  ("rain 5", ["--rain", "5"])]
    print("condition  mode       k: frames with the same class / complete frames, max |dp|")
    for name, weather in conditions:
        for mode in ("dual", "strongest"):
            src = os.path.join(work, f"{name.replace(' ', '_')}_{mode}.pcap")
            subprocess.run([lidarwx, "simulate", "--scene", "empty_road", "--frames", "22",
                            *weather, "--return-mode", mode, "--seed", "3", "--out", src],
                           check=True, capture_output=True)
            header, records = pcap_concat.read_pcap(src)
            base = classify(lidarwx, src)
            line = [f"{name:10s} {mode:9s}"]
            for k in (1, 2, 4):
                path = src.replace(".pcap", f"_drop{k}.pcap")
                pcap_concat.write_pcap(path, header, drop_forward(records, k))
                same = n = 0
                dp = [0.0]
                for key, r in classify(lidarwx, path).items():
                    b = base.get(key)
                    if b is None or b["complete"] != "1":
                        continue
                    n += 1
                    same += r["class"] == b["class"]
                    p = "p_" + b["class"]
                    dp.append(abs(float(r[p]) - float(b[p])))
                line.append(f"k={k}: {same}/{n}, {max(dp):.3f}")
            print("  ".join(line), flush=True)


if __name__ == "__main__":
    main()
