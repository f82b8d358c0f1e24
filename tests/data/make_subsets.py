#!/usr/bin/python3
"""How the recordings in this folder were cut from the originals (see NOTICE).

Usage: make_subsets.py SHARED_DATA_DIR   (writes into this folder)
Classic pcap files are cut after a number of records, header kept; raw payload files
after a number of 1206-byte payloads.
"""
import pathlib
import struct
import sys

HERE = pathlib.Path(__file__).resolve().parent


def cut_pcap(src: pathlib.Path, dst: pathlib.Path, records: int) -> None:
    data = src.read_bytes()
    out = bytearray(data[:24])
    off = 24
    for _ in range(records):
        if off + 16 > len(data):
            break
        incl = struct.unpack("<I", data[off + 8:off + 12])[0]
        out += data[off:off + 16 + incl]
        off += 16 + incl
    dst.write_bytes(bytes(out))


def main() -> None:
    shared = pathlib.Path(sys.argv[1])
    (HERE / "rustlidar_strongest_2018.pcap").write_bytes(
        (shared / "vlp16/rustlidar_strongest_2018.pcap").read_bytes())
    (HERE / "rustlidar_strongest_2014_factory0x21.pcap").write_bytes(
        (shared / "vlp16/rustlidar_strongest_2014_factory0x21.pcap").read_bytes())
    raw = (shared / "vlp16/einride_strongest_1000pkts.bin").read_bytes()
    (HERE / "einride_strongest_400pkts.bin").write_bytes(raw[:400 * 1206])
    cut_pcap(shared / "vlp16/veloview_strongest_20hz_50frames.pcap",
             HERE / "veloview_strongest_20hz_first400.pcap", 400)
    cut_pcap(shared / "hdl32e/rustlidar_hdl32e_monterey.pcap",
             HERE / "rustlidar_hdl32e_first120.pcap", 120)


if __name__ == "__main__":
    main()
