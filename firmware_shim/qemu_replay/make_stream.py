#!/usr/bin/env python3
"""Converts a recording into the replay image's stream format (replay_main.cpp), for .incbin.

Usage: make_stream.py INPUT OUTPUT --name NAME --model strongest|dual [--port 2368]

INPUT: a classic pcap (Ethernet or Linux cooked, IPv4, UDP to --port; microsecond or
nanosecond stamps) whose record times are the receive times, or a raw file of back-to-back
1206-byte VLP-16 payloads whose receive times are the packets' own top-of-hour stamps (the
recording's rhythm). Times are written relative to the first packet, in microseconds.
OUTPUT: "LWXS", u16 version 1, u8 model (0 strongest, 1 dual), u8 0, u32 records,
char name[32], u32 0 (48 bytes); then per record u32 time_us, u16 size, u16 0, payload, zero padding to 4.
"""
import argparse
import pathlib
import struct
import sys

PACKET = 1206
HOUR_US = 3_600_000_000


def raw_records(data: bytes):
    if len(data) % PACKET:
        sys.exit(f"make_stream: raw file size {len(data)} is not a multiple of {PACKET}")
    out, first, previous, wraps = [], None, None, 0
    for off in range(0, len(data), PACKET):
        payload = data[off:off + PACKET]
        stamp = struct.unpack_from("<I", payload, 1200)[0]
        if previous is not None and stamp < previous:
            wraps += 1  # the top of the hour
        previous = stamp
        t = stamp + wraps * HOUR_US
        first = t if first is None else first
        out.append((t - first, payload))
    return out


def pcap_records(data: bytes, port: int):
    magic = data[:4]
    formats = {b"\xd4\xc3\xb2\xa1": ("<", 1), b"\xa1\xb2\xc3\xd4": (">", 1),
               b"\x4d\x3c\xb2\xa1": ("<", 1000), b"\xa1\xb2\x3c\x4d": (">", 1000)}
    if magic not in formats:
        sys.exit("make_stream: not a classic pcap (pcapng: convert it with editcap -F pcap)")
    endian, ns_divisor = formats[magic]
    linktype = struct.unpack_from(endian + "I", data, 20)[0]
    off, out, first = 24, [], None
    while off + 16 <= len(data):
        sec, sub, incl, _ = struct.unpack_from(endian + "IIII", data, off)
        frame = data[off + 16:off + 16 + incl]
        off += 16 + incl
        if linktype == 1:  # Ethernet, optional 802.1Q tags
            l3, ethertype = 14, struct.unpack_from(">H", frame, 12)[0]
            while ethertype == 0x8100:
                ethertype = struct.unpack_from(">H", frame, l3 + 2)[0]
                l3 += 4
        elif linktype == 113:  # Linux cooked
            l3, ethertype = 16, struct.unpack_from(">H", frame, 14)[0]
        else:
            sys.exit(f"make_stream: pcap link type {linktype} is not read")
        if ethertype != 0x0800 or frame[l3 + 9] != 17:
            continue
        l4 = l3 + (frame[l3] & 0x0F) * 4
        dport, length = struct.unpack_from(">HH", frame, l4 + 2)
        if dport != port:
            continue
        payload = frame[l4 + 8:l4 + length]
        t = sec * 1_000_000 + sub // ns_divisor
        first = t if first is None else first
        out.append((t - first, payload))
    return out


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("input", type=pathlib.Path)
    p.add_argument("output", type=pathlib.Path)
    p.add_argument("--name", required=True)
    p.add_argument("--model", choices=["strongest", "dual"], required=True)
    p.add_argument("--port", type=int, default=2368)
    a = p.parse_args()
    data = a.input.read_bytes()
    records = pcap_records(data, a.port) if a.input.suffix == ".pcap" else raw_records(data)
    if not records:
        sys.exit(f"make_stream: no lidar packets in {a.input}")
    name = a.name.encode()
    if len(name) > 31:
        sys.exit("make_stream: --name longer than 31 bytes")
    out = bytearray(b"LWXS" + struct.pack("<HBBI", 1, 1 if a.model == "dual" else 0, 0,
                                          len(records)) + name.ljust(32, b"\0") + bytes(4))
    previous = 0
    for t, payload in records:
        if t < previous:
            sys.exit(f"make_stream: receive times go backwards in {a.input}")
        previous = t
        out += struct.pack("<IHH", t, len(payload), 0) + payload
        out += b"\0" * (-len(payload) % 4)
    a.output.write_bytes(bytes(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
