#!/usr/bin/env python3
"""lidarwx replay into a loopback UDP socket: every payload arrives byte-identical and in
order, the timing follows the recording (duration ratios, loose: the machine is shared).

Usage: test_replay.py LIDARWX_BINARY TEST_DATA_DIR
"""
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import threading
import time

BIN, DATA = sys.argv[1], sys.argv[2]
failures = []


def check(name, ok, detail=""):
    print(("ok   " if ok else "FAIL ") + name + ("" if ok else f": {detail}"))
    if not ok:
        failures.append(name)


def pcap_udp(path, port=None):
    """(time s, dst port, payload) of every Ethernet/IPv4/UDP record of a classic pcap,
    parsed here independently of the tool's libpcap reader."""
    with open(path, "rb") as f:
        data = f.read()
    magic, = struct.unpack_from("<I", data, 0)
    assert magic == 0xA1B2C3D4, "little-endian microsecond pcap expected"
    linktype, = struct.unpack_from("<I", data, 20)
    assert linktype == 1, "Ethernet expected"
    out, off = [], 24
    while off + 16 <= len(data):
        sec, usec, caplen, _ = struct.unpack_from("<IIII", data, off)
        frame = data[off + 16:off + 16 + caplen]
        off += 16 + caplen
        if len(frame) < 42 or frame[12:14] != b"\x08\x00" or frame[23] != 17:
            continue
        ihl = (frame[14] & 0x0F) * 4
        udp = frame[14 + ihl:]
        dst, length = struct.unpack_from(">HH", udp, 2)
        if port is None or dst == port:
            out.append((sec + usec / 1e6, dst, bytes(udp[8:length])))
    return out


def raw_payloads(path):
    with open(path, "rb") as f:
        data = f.read()
    return [data[i:i + 1206] for i in range(0, len(data), 1206)]


def replay(*args, stop_after=None):
    """Runs lidarwx replay to a fresh loopback socket; returns (proc, [(arrival, bytes)])."""
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
    rx.bind(("127.0.0.1", 0))
    rx.settimeout(0.2)
    got, done = [], threading.Event()

    def receive():
        while True:
            try:
                payload = rx.recv(65536)
                got.append((time.monotonic(), payload))
            except socket.timeout:
                if done.is_set():
                    return

    thread = threading.Thread(target=receive)
    thread.start()
    proc = subprocess.Popen([BIN, "replay", *args, "--to", f"127.0.0.1:{rx.getsockname()[1]}"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if stop_after is not None:
        time.sleep(stop_after)
        proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    proc.stdout_text, proc.stderr_text = out, err
    done.set()
    thread.join()
    rx.close()
    return proc, got


def span(arrivals):
    return arrivals[-1][0] - arrivals[0][0]


def sender_ratio(proc):
    m = re.search(r"duration achieved/recorded ([0-9.]+)", proc.stderr_text)
    return float(m.group(1)) if m else None


veloview = os.path.join(DATA, "veloview_strongest_20hz_first400.pcap")
rust = os.path.join(DATA, "rustlidar_strongest_2018.pcap")
einride = os.path.join(DATA, "einride_strongest_400pkts.bin")

# 1. speed 1: content, order, duration
expected = pcap_udp(veloview, 2368)
recorded = expected[-1][0] - expected[0][0]
proc, got = replay(veloview)
check("replay exits 0", proc.returncode == 0, proc.stderr_text)
check("every data payload arrives (position packets are not sent)",
      len(got) == len(expected), f"{len(got)} of {len(expected)}")
check("payloads byte-identical and in order", [g[1] for g in got] == [e[2] for e in expected])
ratio = span(got) / recorded if got else 0
print(f"     speed 1: received over {span(got):.4f} s, recorded {recorded:.4f} s, ratio {ratio:.4f}")
check("speed 1 lasts as long as the recording (0.85..1.2)", 0.85 <= ratio <= 1.2, ratio)
check("the report gives the achieved/recorded duration near 1",
      sender_ratio(proc) is not None and 0.85 <= sender_ratio(proc) <= 1.2, proc.stderr_text)
check("the report gives rates and lateness",
      "packets/s achieved vs" in proc.stderr_text and "lateness max" in proc.stderr_text,
      proc.stderr_text)

# 2. speed 4: a quarter of the time
proc, got = replay(veloview, "--speed", "4")
ratio = span(got) / (recorded / 4) if got else 0
print(f"     speed 4: received over {span(got):.4f} s for {recorded / 4:.4f} s wanted, ratio {ratio:.4f}")
check("speed 4: all payloads in order", [g[1] for g in got] == [e[2] for e in expected])
check("speed 4 takes a quarter of the recording's time (0.75..1.35)", 0.75 <= ratio <= 1.35, ratio)

# 3. two passes: the sequence twice, time continuous (one mean interval between passes)
rust_expected = pcap_udp(rust, 2368)
rust_span = rust_expected[-1][0] - rust_expected[0][0]
gap = rust_span / (len(rust_expected) - 1)
proc, got = replay(rust, "--loops", "2")
check("--loops 2 sends the recording twice in order",
      [g[1] for g in got] == [e[2] for e in rust_expected] * 2, f"{len(got)} datagrams")
ratio = span(got) / (2 * rust_span + gap) if got else 0
print(f"     2 passes: received over {span(got):.4f} s, wanted {2 * rust_span + gap:.4f} s, ratio {ratio:.4f}")
check("two passes last twice the recording plus one interval (0.85..1.25)",
      0.85 <= ratio <= 1.25, ratio)

# 4. --all-udp also sends the position packets, in capture order
everything = pcap_udp(veloview)
proc, got = replay(veloview, "--all-udp", "--speed", "8")
check("--all-udp sends every UDP payload in order",
      [g[1] for g in got] == [e[2] for e in everything] and len(everything) > len(expected),
      f"{len(got)} vs {len(everything)}")

# 5. raw payload file: timing from the sensor's own packet timestamps
raw = raw_payloads(einride)
stamps = [struct.unpack_from("<I", p, 1200)[0] for p in raw]
raw_span = (stamps[-1] - stamps[0]) / 1e6
proc, got = replay(einride)
check("raw file: every payload in order", [g[1] for g in got] == raw, f"{len(got)} of {len(raw)}")
ratio = span(got) / raw_span if got else 0
print(f"     raw file: received over {span(got):.4f} s, sensor stamps span {raw_span:.4f} s")
check("raw file follows the sensor timestamps (0.85..1.2)", 0.85 <= ratio <= 1.2, ratio)

# 6. --loop until SIGINT: clean stop with the report
proc, got = replay(rust, "--loop", "--speed", "2", stop_after=0.5)
passes = re.search(r"\(([0-9.]+) passes\)", proc.stderr_text)
check("--loop stops on SIGINT with exit 0 and a report",
      proc.returncode == 0 and passes is not None and float(passes.group(1)) > 2,
      proc.stderr_text)
n = len(rust_expected)
check("--loop repeats the recording in order",
      len(got) > n and all(g[1] == rust_expected[i % n][2] for i, g in enumerate(got)), len(got))

# 7. errors
bad = subprocess.run([BIN, "replay", os.path.join(DATA, "missing.pcap"), "--to", "127.0.0.1:9"],
                     capture_output=True, text=True)
check("missing file: exit 1, one line naming the file",
      bad.returncode == 1 and len(bad.stderr.strip().splitlines()) == 1
      and "missing.pcap" in bad.stderr, bad.stderr)
bad = subprocess.run([BIN, "replay", rust, "--to", "127.0.0.1"], capture_output=True, text=True)
check("--to without a port: exit 2", bad.returncode == 2 and "HOST:PORT" in bad.stderr, bad.stderr)
bad = subprocess.run([BIN, "replay", rust, "--to", "127.0.0.1:9", "--speed", "0"],
                     capture_output=True, text=True)
check("--speed 0 is a usage error", bad.returncode == 2, bad.stderr)

print(f"{len(failures)} failed")
sys.exit(1 if failures else 0)
