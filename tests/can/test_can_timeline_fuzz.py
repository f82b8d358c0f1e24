#!/usr/bin/env python3
"""Random and mutated candump logs into tools/scripts/can_timeline.py (the Python reader of the
daemon's candump log with the DBC; the project has no C++ candump reader). Whatever the log
holds, the tool must end with its own exit code and message, never a Python traceback:
  - well-formed lines with random IDs, lengths and payloads (raw values with no name in the
    DBC, bad CRCs, short frames) decode and print (exit 0 or 1);
  - lines with random bytes changed, dropped or inserted give exit 0, 1 or 2 with a
    one-line message.
Seeded: the same inputs every run.

Usage: test_can_timeline_fuzz.py [ROUNDS]   (default 200 logs of each kind)
"""
import contextlib
import io
import os
import random
import sys
import tempfile
import traceback

HERE = os.path.dirname(os.path.abspath(__file__))
TOOL = os.path.join(HERE, "..", "..", "tools", "scripts", "can_timeline.py")
sys.path.insert(0, os.path.dirname(TOOL))
import can_timeline  # noqa: E402
IDS = [0x5A0, 0x5A1, 0x5A2, 0x5A0, 0x5A1, 0x5A2, 0x123]  # mostly the lidarwx frames


def well_formed(rng):
    lines, t = [], 1700000000.0
    for _ in range(rng.randint(1, 30)):
        t += rng.uniform(0.0, 0.2)
        n = 8 if rng.random() < 0.8 else rng.randint(0, 8)
        payload = bytes(rng.getrandbits(8) for _ in range(n)).hex().upper()
        lines.append(f"({t:.6f}) can0 {rng.choice(IDS):03X}#{payload}")
    return "\n".join(lines) + "\n"


def mutated(rng):
    text = bytearray(well_formed(rng).encode())
    for _ in range(rng.randint(1, 6)):
        i = rng.randrange(len(text))
        op = rng.randrange(3)
        if op == 0:
            text[i] = rng.choice(b"()#.: 0123456789ABCDEFxZ\n")
        elif op == 1:
            del text[i]
        else:
            text.insert(i, rng.getrandbits(8) & 0x7F)
    return bytes(text)


def run(log_bytes, work):
    """can_timeline.main() in this process (one canmatrix import for all logs)."""
    path = os.path.join(work, "can.log")
    with open(path, "wb") as f:
        f.write(log_bytes)
    out, err = io.StringIO(), io.StringIO()
    sys.argv = [TOOL, path, "--all"]
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = can_timeline.main()
    except SystemExit as e:
        rc = e.code
    except Exception:  # noqa: BLE001 - any escaping exception is the failure looked for
        rc, err = None, io.StringIO(traceback.format_exc())
    return rc, out.getvalue(), err.getvalue()


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    rng = random.Random(20261217)
    failures = []
    with tempfile.TemporaryDirectory() as work:
        for kind, make, allowed in (("well-formed", well_formed, {0, 1}),
                                    ("mutated", mutated, {0, 1, 2})):
            for i in range(rounds):
                data = make(rng)
                data = data.encode() if isinstance(data, str) else data
                rc, out, err = run(data, work)
                if rc not in allowed or "Traceback" in err or not (out or err).strip():
                    failures.append(f"{kind} log {i}: exit {rc}\n{data.decode(errors='replace')}"
                                    f"\n{err.strip().splitlines()[-1] if err.strip() else ''}")
    for f in failures[:5]:
        print("FAIL", f)
    print(f"{2 * rounds - len(failures)} passed, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
