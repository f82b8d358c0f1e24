#!/usr/bin/env python3
"""Splits an HDL-32E recording into one CSV point cloud per revolution, for
`lidarwx convert` (docs/convert.md): the library refuses HDL-32E packets, so this decodes
them with the HDL-32E's own geometry (32 lasers, -30.67..+10.67 deg in 4/3 deg steps, no
vertical offsets; 12 blocks of 32 records per 1206-byte packet; distance in 2 mm units).

Usage: hdl32e_to_clouds.py RECORDING.pcap OUT_DIR [--cut-azimuth DEG] [--partial]
                          [--calibration VELODYNE.yaml]
--calibration reads another 32-laser Velodyne with the same packet layout (e.g. a VLP-32C,
product 0x28) from a Velodyne calibration file: per laser vert_correction and
rot_correction (radians; azimuth = block azimuth - rot_correction), and
distance_resolution (m).
Writes OUT_DIR/000000.csv ... (columns x,y,z,intensity,ring; metres, REP-103 axes, the
Velodyne azimuth clockwise from +x) for every revolution from cut to cut; --partial keeps the
incomplete first and last revolutions too. Prints one line: revolutions and points written.
Importable: hdl32e_points(), revolutions().
"""
import argparse
import math
import os
import struct
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pcap_concat import read_pcap  # noqa: E402

# Packet order, from the HDL-32E manual; its lasers share one origin.
HDL32E_ELEVATION = [-30.67, -9.33, -29.33, -8.00, -28.00, -6.67, -26.67, -5.33, -25.33, -4.00,
                    -24.00, -2.67, -22.67, -1.33, -21.33, 0.00, -20.00, 1.33, -18.67, 2.67,
                    -17.33, 4.00, -16.00, 5.33, -14.67, 6.67, -13.33, 8.00, -12.00, 9.33,
                    -10.67, 10.67]
HDL32E_PRODUCT = 0x21


def udp_payload(frame):
    """The UDP payload of an Ethernet (optionally VLAN-tagged) IPv4 frame, else None."""
    at = 12
    ethertype = struct.unpack_from(">H", frame, at)[0]
    if ethertype == 0x8100:
        at += 4
        ethertype = struct.unpack_from(">H", frame, at)[0]
    if ethertype != 0x0800 or len(frame) < at + 2 + 20 + 8:
        return None
    ip = at + 2
    if frame[ip + 9] != 17:
        return None
    udp = ip + 4 * (frame[ip] & 0x0F)
    return frame[udp + 8:]


def read_calibration(path):
    """(elevations deg, azimuth corrections deg, distance resolution m) of a Velodyne
    calibration YAML (the flat form ROS drivers and nebula use)."""
    lasers, resolution = {}, 0.002
    current = {}
    with open(path) as f:
        for line in f:
            key, _, value = line.strip().strip("{},").partition(":")
            key, value = key.strip(), value.strip().rstrip(",")
            if key in ("vert_correction", "rot_correction", "laser_id"):
                current[key] = float(value)
                if {"vert_correction", "rot_correction", "laser_id"} <= current.keys():
                    lasers[int(current["laser_id"])] = current
                    current = {}
            elif key == "distance_resolution":
                resolution = float(value)
    if sorted(lasers) != list(range(32)):
        raise ValueError(f"{path}: expected lasers 0..31, found {len(lasers)}")
    return ([math.degrees(lasers[i]["vert_correction"]) for i in range(32)],
            [math.degrees(lasers[i]["rot_correction"]) for i in range(32)], resolution)


def hdl32e_points(path, calibration=None):
    """Yields (block azimuth deg, [(x, y, z, intensity, ring)]) for every firing in order."""
    elevation, rotation, resolution = (
        calibration if calibration else (HDL32E_ELEVATION, [0.0] * 32, 0.002))
    _, records = read_pcap(path)
    for _, frame in records:
        payload = udp_payload(frame)
        if payload is None or len(payload) != 1206:
            continue  # position packets (554-byte frames) and anything else
        if calibration is None and payload[1205] != HDL32E_PRODUCT:
            raise ValueError(f"{path}: product byte 0x{payload[1205]:02x} is not an HDL-32E")
        for b in range(12):
            flag, az_cdeg = struct.unpack_from("<HH", payload, 100 * b)
            if flag != 0xEEFF or az_cdeg >= 36000:
                continue
            points = []
            for ring in range(32):
                raw, intensity = struct.unpack_from("<HB", payload, 100 * b + 4 + 3 * ring)
                if raw == 0:
                    continue
                r = raw * resolution
                el = math.radians(elevation[ring])
                az = math.radians(az_cdeg / 100.0 - rotation[ring])
                rho = r * math.cos(el)
                points.append((rho * math.cos(az), -rho * math.sin(az), r * math.sin(el),
                               intensity, ring))
            yield az_cdeg / 100.0, points


def revolutions(path, cut_deg=180.0, partial=False, calibration=None):
    """Lists of points, one per revolution from cut to cut (and the partial ends if asked)."""
    current, out, seen_cut, previous = [], [], False, None
    for az, points in hdl32e_points(path, calibration):
        rel = (az - cut_deg) % 360.0
        if previous is not None and rel < previous - 180.0:  # crossed the cut
            if seen_cut or partial:
                out.append(current)
            current, seen_cut = [], True
        previous = rel
        current.extend(points)
    if partial and current:
        out.append(current)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("recording")
    parser.add_argument("out_dir")
    parser.add_argument("--cut-azimuth", type=float, default=180.0)
    parser.add_argument("--partial", action="store_true")
    parser.add_argument("--calibration")
    args = parser.parse_args()
    try:
        calibration = read_calibration(args.calibration) if args.calibration else None
        clouds = revolutions(args.recording, args.cut_azimuth, args.partial, calibration)
    except (OSError, ValueError, struct.error) as e:
        print(f"hdl32e_to_clouds: {e}", file=sys.stderr)
        return 1
    os.makedirs(args.out_dir, exist_ok=True)
    for n, cloud in enumerate(clouds):
        with open(os.path.join(args.out_dir, f"{n:06d}.csv"), "w") as f:
            f.write("x,y,z,intensity,ring\n")
            for x, y, z, i, ring in cloud:
                f.write(f"{x:.4f},{y:.4f},{z:.4f},{i},{ring}\n")
    print(f"{args.out_dir}: {len(clouds)} revolutions, {sum(map(len, clouds))} points")
    return 0


if __name__ == "__main__":
    sys.exit(main())
