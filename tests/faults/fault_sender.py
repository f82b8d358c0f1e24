#!/usr/bin/python3
"""Fault-injecting UDP sender for lidarwxd: reads a VLP-16 recording, applies a seeded,
reproducible fault plan and sends the datagrams with their recorded timing (or faster).

Faults (each one a transform of the send plan; the command line applies them in this order):
  loops (payloads unchanged, as a replayer sends them; or with continuous timestamps, a
  longer recording), sensor timestamp jumps (bytes 1200..1203 of every following packet
  moved by a delta, mod one hour), reorder by k slots, a stray old packet, duplicates,
  corruption (block flag, azimuth, return-mode byte, truncation: refused by the packet
  check; noise in the returns: undetectable, decoded; random bytes), bursts (consecutive
  packets dropped; with the timing kept that is a link stall), random loss (seeded), a
  second source (another socket and address sending another recording), a rate factor
  (a flood).

Usage (by hand, against a running lidarwxd):
  fault_sender.py REC --to 127.0.0.1:PORT [--speed X] [--seed N] [--loops N]
      [--loss P] [--burst I:N] [--corrupt I:KIND] [--duplicate I] [--stray-old I:AGE]
      [--reorder I:K] [--jump I:SECONDS] [--second REC2 --second-from ADDR]
REC: classic pcap (Ethernet/IPv4/UDP to --port, default 2368) or a raw file of back-to-back
1206-byte payloads (timing from the packets' own timestamps). Indexes count the clean data
packets of the plan as it stands when the fault is applied. Prints what it sent, per source.
Importable: load(), the transforms, send().
"""
import argparse
import os
import random
import socket
import struct
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools", "scripts"))
import pcap_concat  # noqa: E402

PAYLOAD = 1206
STAMP = 1200           # sensor timestamp: u32 LE, microseconds past the hour
MODE = 1204            # return-mode byte (0x37 strongest, 0x38 last, 0x39 dual)
HOUR_US = 3600 * 1000000
BLOCK = 100            # 12 blocks: flag 0xFFEE, azimuth u16 LE (centidegrees), 32 records


class Datagram:
    """One send: when (microseconds from the plan's start), what, from which source, and
    what the plan did to it (`fault`: None, or the name of the fault)."""
    __slots__ = ("t_us", "payload", "source", "fault")

    def __init__(self, t_us, payload, source=0, fault=None):
        self.t_us, self.payload, self.source, self.fault = t_us, payload, source, fault

    def copy(self, **kw):
        d = Datagram(self.t_us, self.payload, self.source, self.fault)
        for k, v in kw.items():
            setattr(d, k, v)
        return d


def stamp(payload):
    return struct.unpack_from("<I", payload, STAMP)[0]


def with_stamp(payload, value):
    b = bytearray(payload)
    struct.pack_into("<I", b, STAMP, value % HOUR_US)
    return bytes(b)


def is_data(d):
    return len(d.payload) == PAYLOAD and d.fault is None


def udp_payload(frame, port):
    """The UDP payload of an Ethernet/IPv4 frame sent to `port`, or None."""
    if len(frame) < 42 or frame[12:14] != b"\x08\x00" or frame[23] != 17:
        return None
    ihl = (frame[14] & 0x0F) * 4
    udp = frame[14 + ihl:]
    dst, length = struct.unpack_from(">HH", udp, 2)
    return bytes(udp[8:length]) if dst == port else None


def load(path, port=2368):
    """[Datagram] of the recording's lidar data packets, times from 0."""
    data = open(path, "rb").read()
    if data[:4] == b"\xd4\xc3\xb2\xa1":
        _, records = pcap_concat.read_pcap(path)
        out = [(t, udp_payload(f, port)) for t, f in records]
        out = [(t, p) for t, p in out if p is not None and len(p) == PAYLOAD]
    else:
        if len(data) % PAYLOAD:
            raise ValueError(f"{path}: neither a pcap nor whole 1206-byte payloads")
        payloads = [data[i:i + PAYLOAD] for i in range(0, len(data), PAYLOAD)]
        first = stamp(payloads[0])
        out = [((stamp(p) - first) % HOUR_US, p) for p in payloads]
    if not out:
        raise ValueError(f"{path}: no lidar data packets to port {port}")
    t0 = out[0][0]
    return [Datagram(t - t0, p) for t, p in out]


def azimuth(payload):
    return struct.unpack_from("<H", payload, 2)[0]


def whole_revolutions(plan, cut_cdeg=18000):
    """The packets from the first whose first block lies past the frame cut to the last
    before the final such crossing: whole revolutions, so that a loop seam is no azimuth
    gap and a frame lost there is the timestamp handling's cost alone."""
    rel = [(azimuth(d.payload) - cut_cdeg) % 36000 for d in plan]
    cuts = [i for i in range(1, len(plan)) if rel[i] < rel[i - 1]]
    out = plan[cuts[0]:cuts[-1]]
    t0 = out[0].t_us
    return [d.copy(t_us=d.t_us - t0) for d in out]


def write_pcap(path, plan, src=("10.0.0.2", 2368), dst=("10.0.0.1", 2368)):
    """The plan as a classic pcap, Ethernet/IPv4/UDP (IP checksum set, UDP checksum 0)."""
    def ip4(a):
        return socket.inet_aton(a)
    records = []
    for n, d in enumerate(plan):
        udp = struct.pack(">HHHH", src[1], dst[1], 8 + len(d.payload), 0) + d.payload
        hdr = struct.pack(">BBHHHBBH4s4s", 0x45, 0, 20 + len(udp), n & 0xFFFF, 0x4000, 64, 17,
                          0, ip4(src[0]), ip4(dst[0]))
        words = sum(struct.unpack(">10H", hdr))
        while words >> 16:
            words = (words & 0xFFFF) + (words >> 16)
        hdr = hdr[:10] + struct.pack(">H", ~words & 0xFFFF) + hdr[12:]
        eth = b"\x02\x00\x00\x00\x00\x01" + b"\x02\x00\x00\x00\x00\x02" + b"\x08\x00"
        records.append((round(d.t_us), eth + hdr + udp))
    header = struct.pack("<IHHiIII", 0xA1B2C3D4, 2, 4, 0, 0, 65535, 1)
    pcap_concat.write_pcap(path, header, records)


def write_raw(path, plan):
    """The payloads back to back (the raw format `lidarwx features` also reads)."""
    with open(path, "wb") as f:
        for d in plan:
            f.write(d.payload)


def period_us(plan):
    data = [d for d in plan if is_data(d)]
    return (data[-1].t_us - data[0].t_us) / max(1, len(data) - 1)


def loop(plan, passes, continuous_stamps=False):
    """The plan `passes` times, send time continuing one packet period after each pass.
    Payloads unchanged (a looping replayer: the sensor time jumps back at every seam), or
    with continuous_stamps the sensor time moves on with the send time (a longer recording)."""
    span = plan[-1].t_us - plan[0].t_us + period_us(plan)
    out = []
    for k in range(passes):
        shift = round(k * span)
        for d in plan:
            p = d.payload
            if continuous_stamps and len(p) == PAYLOAD:
                p = with_stamp(p, stamp(p) + shift)
            out.append(d.copy(t_us=d.t_us + shift, payload=p))
    return out


def speed(plan, factor):
    """Send `factor` times faster (a flood when the factor is large)."""
    return [d.copy(t_us=d.t_us / factor) for d in plan]


def data_index(plan, i):
    """Position in `plan` of its i-th clean data packet."""
    n = -1
    for pos, d in enumerate(plan):
        if is_data(d):
            n += 1
            if n == i:
                return pos
    raise IndexError(f"data packet {i} of {n + 1}")


def drop_random(plan, fraction, seed, first=0, last=None):
    """Drops each data packet with index in [first, last) with probability `fraction`.
    Returns (plan, number dropped)."""
    rng = random.Random(seed)
    out, dropped, i = [], 0, -1
    for d in plan:
        if is_data(d):
            i += 1
            if i >= first and (last is None or i < last) and rng.random() < fraction:
                dropped += 1
                continue
        out.append(d)
    return out, dropped


def drop_burst(plan, i, count):
    """Drops data packets i .. i+count-1; the others keep their send times (a stall)."""
    a, b = data_index(plan, i), data_index(plan, i + count - 1)
    return plan[:a] + plan[b + 1:]


def corrupt(plan, i, kind, seed=0):
    """Corrupts data packet i in place. Kinds refused by the packet check: flag, azimuth,
    mode, truncate; not detectable (VLP-16 packets have no checksum): noise; anything:
    bytes (random bytes at random places)."""
    rng = random.Random(seed * 1000003 + i)
    pos = data_index(plan, i)
    b = bytearray(plan[pos].payload)
    block = rng.randrange(12) * BLOCK
    if kind == "flag":
        b[block:block + 2] = b"\x00\x00"
    elif kind == "azimuth":
        struct.pack_into("<H", b, block + 2, 0xFFFF)
    elif kind == "mode":
        b[MODE] = 0x00
    elif kind == "truncate":
        b = b[:rng.randrange(1, PAYLOAD)]  # 0 bytes: dropped by the socket layer
    elif kind == "noise":
        for _ in range(16):
            at = block + 4 + rng.randrange(96)
            b[at] = rng.randrange(256)
    elif kind == "bytes":
        for _ in range(rng.randrange(1, 9)):
            b[rng.randrange(PAYLOAD)] = rng.randrange(256)
    else:
        raise ValueError(f"unknown corruption {kind!r}")
    plan = list(plan)
    # Noise leaves a well-formed packet: it is still data to later transforms.
    plan[pos] = plan[pos].copy(payload=bytes(b), fault=None if kind == "noise" else kind)
    return plan


def duplicate(plan, i):
    """Sends data packet i twice in a row."""
    pos = data_index(plan, i)
    return plan[:pos + 1] + [plan[pos].copy(fault="duplicate")] + plan[pos + 1:]


def stray_old(plan, i, age):
    """After data packet i, sends again the packet `age` packets older (a late straggler)."""
    pos, old = data_index(plan, i), data_index(plan, i - age)
    return plan[:pos + 1] + [plan[old].copy(t_us=plan[pos].t_us, fault="stray_old")] + plan[pos + 1:]


def reorder(plan, i, k):
    """Data packet i is sent k slots late: after packet i+k, at that packet's time."""
    pos, later = data_index(plan, i), data_index(plan, i + k)
    moved = plan[pos].copy(t_us=plan[later].t_us)
    return plan[:pos] + plan[pos + 1:later + 1] + [moved] + plan[later + 1:]


def jump_stamps(plan, i, delta_us):
    """The sensor timestamp of data packet i and every later packet moves by delta_us
    (a sensor clock resync or reboot); the send times do not change."""
    pos = data_index(plan, i)
    return plan[:pos] + [d.copy(payload=with_stamp(d.payload, stamp(d.payload) + delta_us))
                         if len(d.payload) >= STAMP + 4 else d for d in plan[pos:]]


def merge(plan, other, source):
    """Interleaves another plan (from source number `source`) by send time."""
    tagged = [d.copy(source=source) for d in other]
    return sorted(plan + tagged, key=lambda d: d.t_us)


def send(plan, to, sources=("127.0.0.1",), lead_s=0.02):
    """Sends the plan to `to` (host, port) at its times, on one socket per source address.
    Absolute targets on the monotonic clock: a late send does not shift the next one.
    Returns (wall time of the first send, wall time of the last, per-source send counts)."""
    socks = []
    for addr in sources:
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind((addr, 0))
        socks.append(s)
    counts = [0] * len(socks)
    start = time.monotonic() + lead_s
    wall_first = None
    for d in plan:
        target = start + d.t_us / 1e6
        delay = target - time.monotonic()
        if delay > 0.0005:
            time.sleep(delay)
        socks[d.source].sendto(d.payload, to)
        counts[d.source] += 1
        if wall_first is None:
            wall_first = time.time()
    wall_last = time.time()
    for s in socks:
        s.close()
    return wall_first, wall_last, counts


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("recording")
    ap.add_argument("--to", required=True, help="HOST:PORT")
    ap.add_argument("--port", type=int, default=2368, help="lidar port in a pcap")
    ap.add_argument("--speed", type=float, default=1.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--loops", type=int, default=1)
    ap.add_argument("--loss", type=float, default=0.0, help="random loss fraction")
    ap.add_argument("--burst", action="append", default=[], help="I:N drop N packets from I")
    ap.add_argument("--corrupt", action="append", default=[], help="I:KIND")
    ap.add_argument("--duplicate", action="append", default=[], type=int, help="I")
    ap.add_argument("--stray-old", action="append", default=[], help="I:AGE")
    ap.add_argument("--reorder", action="append", default=[], help="I:K")
    ap.add_argument("--jump", action="append", default=[], help="I:SECONDS (negative: back)")
    ap.add_argument("--second", help="recording sent by a second source")
    ap.add_argument("--second-from", default="127.0.0.2", help="its source address")
    a = ap.parse_args()
    host, port = a.to.rsplit(":", 1)
    plan = load(a.recording, a.port)
    applied = []
    if a.loops > 1:
        plan = loop(plan, a.loops)
        applied.append(f"loops {a.loops}")
    for spec in a.jump:
        i, s = spec.split(":")
        plan = jump_stamps(plan, int(i), round(float(s) * 1e6))
        applied.append(f"jump {s} s at {i}")
    for spec in a.reorder:
        i, k = map(int, spec.split(":"))
        plan = reorder(plan, i, k)
        applied.append(f"{i} sent {k} late")
    for spec in a.stray_old:
        i, age = map(int, spec.split(":"))
        plan = stray_old(plan, i, age)
        applied.append(f"stray {i - age} after {i}")
    for i in a.duplicate:
        plan = duplicate(plan, i)
        applied.append(f"duplicate {i}")
    for spec in a.corrupt:
        i, kind = spec.split(":")
        plan = corrupt(plan, int(i), kind, a.seed)
        applied.append(f"{kind} {i}")
    for spec in a.burst:
        i, n = map(int, spec.split(":"))
        plan = drop_burst(plan, i, n)
        applied.append(f"burst {n} from {i}")
    if a.loss > 0:
        plan, dropped = drop_random(plan, a.loss, a.seed)
        applied.append(f"{dropped} dropped at random")
    sources = ["127.0.0.1"]
    if a.second:
        plan = merge(plan, load(a.second, a.port), 1)
        sources.append(a.second_from)
    plan = speed(plan, a.speed)
    t0, t1, counts = send(plan, (host, int(port)), sources)
    print(f"fault_sender: sent {sum(counts)} datagrams in {t1 - t0:.3f} s (per source "
          f"{counts}); {', '.join(applied) or 'no faults'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
