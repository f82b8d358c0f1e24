#!/usr/bin/env python3
"""Classifies real recordings with a model pair and prints, per recording and return mode,
how the complete frames were called: the check of docs/model-card.md that every real clear
recording stays Clear (and is not reported NotAssessable).

Usage: real_recordings_report.py LIDARWX_BINARY [--models DIR] [--work DIR]
           [--hdl32e PCAP]... [--clouds PATH]... [VLP16_RECORDING...]
A VLP16_RECORDING (pcap or raw payload file) is classified as recorded, and as dual return
through `lidarwx simulate --clear`; an --hdl32e recording is decoded by
tools/scripts/hdl32e_to_clouds.py, and --clouds (a file or folder `lidarwx convert` reads) is
converted, both in both return modes.
--models DIR takes DIR/vlp16_dual.lwxm and DIR/vlp16_strongest.lwxm (default: the shipped
models compiled into the binary). Exit status 1 when any complete frame is not clear.
"""
import argparse
import collections
import csv
import io
import os
import subprocess
import sys
import tempfile

TOOLS = os.path.dirname(os.path.abspath(__file__))


def run(binary, *args):
    result = subprocess.run([binary, *args], capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError("lidarwx %s: %s" % (" ".join(args), result.stderr.strip()))
    return result.stdout


def classify(binary, pcap, model):
    args = ["classify", pcap] + (["--model", model] if model else [])
    rows = list(csv.DictReader(io.StringIO(run(binary, *args))))
    return collections.Counter(r["class"] for r in rows if r["complete"] == "1")


def variants(binary, recording, kind, work):
    """(label, return mode, pcap) for every way a recording is classified."""
    base = os.path.basename(recording.rstrip("/"))
    if kind == "hdl32e":
        clouds = os.path.join(work, base + ".clouds")
        subprocess.run([sys.executable, os.path.join(TOOLS, "hdl32e_to_clouds.py"), recording,
                        clouds], check=True, capture_output=True)
        recording = clouds
    if kind != "vlp16":
        for mode in ("dual", "strongest"):
            out = os.path.join(work, "%s.%s.pcap" % (base, mode))
            run(binary, "convert", recording, "--out", out, "--return-mode", mode)
            yield "converted", mode, out
        return
    yield "as recorded", "strongest", recording
    dual = os.path.join(work, base + ".dual.pcap")
    run(binary, "simulate", "--in", recording, "--clear", "--out", dual)
    yield "as dual", "dual", dual


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("binary")
    parser.add_argument("recordings", nargs="*")
    parser.add_argument("--hdl32e", action="append", default=[])
    parser.add_argument("--clouds", action="append", default=[])
    parser.add_argument("--models")
    parser.add_argument("--work")
    args = parser.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="lidarwx_real_")
    os.makedirs(work, exist_ok=True)
    failed = False
    print("| recording | input | mode | complete frames | calls |")
    print("|---|---|---|---:|---|")
    inputs = ([(r, "vlp16") for r in args.recordings] + [(r, "hdl32e") for r in args.hdl32e] +
              [(r, "clouds") for r in args.clouds])
    for recording, kind in inputs:
        for label, mode, pcap in variants(args.binary, recording, kind, work):
            model = os.path.join(args.models, "vlp16_%s.lwxm" % mode) if args.models else None
            calls = classify(args.binary, pcap, model)
            total = sum(calls.values())
            failed |= total == 0 or set(calls) != {"clear"}
            text = ", ".join("%s %d" % kv for kv in sorted(calls.items()))
            print("| %s | %s | %s | %d | %s |" % (os.path.basename(recording.rstrip("/")), label,
                                                mode, total, text or "none"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
