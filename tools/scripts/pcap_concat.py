#!/usr/bin/env python3
"""Joins VLP-16 pcap recordings (classic pcap, microsecond stamps, Ethernet/IPv4/UDP, as
`lidarwx simulate` writes them) into one continuous recording: each segment's capture times
and the sensor's own packet timestamps (payload bytes 1200..1203, microseconds past the
hour) are shifted so it starts one packet period after the previous segment ends. Optionally
drops a fraction of the data packets (a lossy link).

Usage: pcap_concat.py --out OUT.pcap [--drop-fraction F --drop-from S --drop-to S --seed N] IN...
Prints one line per segment: "segment FILE start_s end_s packets" (times relative to the start).
Importable: read_pcap(), write_pcap(), concat().
"""
import argparse
import random
import struct
import sys

PAYLOAD = 1206
HOUR_US = 3600 * 1000000


def read_pcap(path):
    """(header bytes, [(t_us, frame bytes)]); classic little-endian pcap, microsecond or
    nanosecond stamps (a nanosecond file's header is returned with the microsecond magic, as
    its stamps are converted)."""
    data = open(path, "rb").read()
    magic = struct.unpack("<I", data[:4])[0]
    if magic not in (0xA1B2C3D4, 0xA1B23C4D):
        raise ValueError(f"{path}: not a little-endian classic pcap")
    divisor = 1000 if magic == 0xA1B23C4D else 1
    header = struct.pack("<I", 0xA1B2C3D4) + data[4:24]
    records = []
    at = 24
    while at + 16 <= len(data):
        sec, frac, incl, _orig = struct.unpack("<IIII", data[at:at + 16])
        records.append((sec * 1000000 + frac // divisor, data[at + 16:at + 16 + incl]))
        at += 16 + incl
    return header, records


def write_pcap(path, header, records):
    with open(path, "wb") as f:
        f.write(header)
        for t, frame in records:
            f.write(struct.pack("<IIII", t // 1000000, t % 1000000, len(frame), len(frame)))
            f.write(frame)


def sensor_stamp(frame):
    return struct.unpack("<I", frame[-PAYLOAD + 1200:-PAYLOAD + 1204])[0]


def with_sensor_stamp(frame, stamp):
    b = bytearray(frame)
    b[-PAYLOAD + 1200:-PAYLOAD + 1204] = struct.pack("<I", stamp % HOUR_US)
    return bytes(b)


def concat(paths):
    """Joined records and the segments: [(path, start_us, end_us, count)], times from 0."""
    header = None
    out = []
    segments = []
    next_t = None
    for path in paths:
        h, recs = read_pcap(path)
        header = header or h
        recs = [r for r in recs if len(r[1]) >= PAYLOAD + 42]
        if not recs:
            continue
        period = (recs[-1][0] - recs[0][0]) // max(1, len(recs) - 1)
        shift = 0 if next_t is None else next_t - recs[0][0]
        first = None
        for t, frame in recs:
            t2 = t + shift
            # Sensor time moves with the capture time (unwrapped over the hour).
            s2 = sensor_stamp(frame) + shift
            out.append((t2, with_sensor_stamp(frame, s2)))
            first = t2 if first is None else first
        segments.append((path, first, out[-1][0], len(recs)))
        next_t = out[-1][0] + period
    t0 = out[0][0] if out else 0
    return header, out, [(p, a - t0, b - t0, n) for p, a, b, n in segments]


def drop(records, fraction, t_from_us, t_to_us, seed):
    rng = random.Random(seed)
    t0 = records[0][0]
    kept = []
    for t, frame in records:
        inside = t_from_us <= t - t0 < t_to_us
        if inside and rng.random() < fraction:
            continue
        kept.append((t, frame))
    return kept


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("inputs", nargs="+")
    ap.add_argument("--out", required=True)
    ap.add_argument("--drop-fraction", type=float, default=0.0)
    ap.add_argument("--drop-from", type=float, default=0.0, help="seconds from the start")
    ap.add_argument("--drop-to", type=float, default=1e9)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    header, recs, segments = concat(a.inputs)
    if a.drop_fraction > 0:
        recs = drop(recs, a.drop_fraction, int(a.drop_from * 1e6), int(a.drop_to * 1e6), a.seed)
    write_pcap(a.out, header, recs)
    for p, s, e, n in segments:
        print(f"segment {p} {s / 1e6:.3f} {e / 1e6:.3f} {n}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
