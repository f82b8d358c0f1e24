#!/usr/bin/python3
"""Reads a log written by CandumpLogSink with python-can's CanutilsLogReader and with
can-utils' log2asc, and checks every frame's time, identifier, kind and data.

Usage: check_candump_log.py WRITE_CANDUMP_LOG_BINARY
"""
import os
import subprocess
import sys
import tempfile
import time

import can

START_US = 1700000000000000
# (offset us, id, extended, data): keep in step with write_candump_log.cpp
FRAMES = [
    (0, 0x5A0, False, bytes.fromhex("0011223344556677")),
    (10000, 0x18FEF1FE, True, bytes.fromhex("ABCD0F")),
    (20001, 0x001, False, b""),
    (30999, 0x7FF, False, b"\xff"),
    (1000000, 0x42, True, b"\x01\x02"),
    (1234567, 0x1FFFFFFF, True, bytes.fromhex("DEADBEEF00010203")),
]

failures = []


def check(name, ok, detail=""):
    print(("ok   " if ok else "FAIL ") + name + ("" if ok else f": {detail}"))
    if not ok:
        failures.append(name)


with tempfile.TemporaryDirectory() as tmp:
    log = os.path.join(tmp, "frames.log")
    subprocess.run([sys.argv[1], log], check=True)
    with open(log) as f:
        text = f.read()
    print(text, end="")
    check("one line per frame", len(text.splitlines()) == len(FRAMES), text)

    # python-can
    messages = list(can.CanutilsLogReader(log))
    check("python-can reads every frame", len(messages) == len(FRAMES), len(messages))
    for i, (m, (offset, ident, ext, data)) in enumerate(zip(messages, FRAMES)):
        got = (round(m.timestamp * 1e6), m.arbitration_id, m.is_extended_id, bytes(m.data),
               m.dlc, m.channel, m.is_error_frame, m.is_remote_frame, m.is_fd)
        want = (START_US + offset, ident, ext, data, len(data), "vcan0", False, False, False)
        check(f"python-can frame {i}", got == want, f"{got} != {want}")

    # can-utils log2asc: header with the first frame's date, then relative times
    asc = subprocess.run(["log2asc", "-I", log, "vcan0"], capture_output=True, text=True,
                         check=True).stdout
    lines = asc.splitlines()
    check("log2asc date line is the first frame's time",
          lines and lines[0] == "date " + time.ctime(START_US // 1000000), lines[:1])
    rows = [l.split() for l in lines if l.startswith(" ")]
    check("log2asc converts every frame", len(rows) == len(FRAMES), asc)
    for i, (row, (offset, ident, ext, data)) in enumerate(zip(rows, FRAMES)):
        want = [f"{offset / 1e6:.6f}", "1", f"{ident:X}" + ("x" if ext else ""), "Rx", "d",
                str(len(data))] + [f"{b:02X}" for b in data]
        check(f"log2asc frame {i}", row == want, f"{row} != {want}")

print(f"{len(failures)} failed")
sys.exit(1 if failures else 0)
