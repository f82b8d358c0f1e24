#!/usr/bin/env python3
"""End-to-end checks of the lidarwx command-line tool on the bundled recordings.

Usage: test_cli.py LIDARWX_BINARY TEST_DATA_DIR
Prints 'N passed, N failed' and exits non-zero on any failure.
"""
import csv
import io
import os
import struct
import subprocess
import sys
import tempfile

FEATURES = ["n_echo1", "n_echo2", "n_echo3", "mean_r_echo1", "mean_r_echo2", "mean_r_echo3",
            "mean_echo", "var_echo", "mean_r", "mean_phi", "mean_theta", "var_intensity",
            "mean_intensity", "eig_x", "eig_y", "eig_z"] + [
            "iso%d_r%d_i%d" % (s, r, i) for s in (1, 2) for r in range(3) for i in range(3)] + [
            "iso%d_r%d" % (s, r) for s in (1, 2) for r in range(3)] + [
            "empty_band%d" % b for b in range(4)] + [
            "range_p50", "range_p90", "far_share_20m", "far_share_40m", "rel_intensity"]

BIN, DATA = sys.argv[1], sys.argv[2]
results = []


def run(*args):
    return subprocess.run([BIN, *args], capture_output=True, text=True, timeout=120)


def check(name, condition, detail=""):
    results.append(condition)
    print(("ok   " if condition else "FAIL ") + name + ("" if condition else f": {detail}"))


def one_line_error(proc, must_mention):
    lines = [l for l in proc.stderr.splitlines() if l.strip()]
    return proc.returncode != 0 and len(lines) == 1 and must_mention in lines[0], proc.stderr


einride = os.path.join(DATA, "einride_strongest_400pkts.bin")
veloview = os.path.join(DATA, "veloview_strongest_20hz_first400.pcap")

# features: header, one row per frame, 16 named features, byte-identical between runs
first = run("features", einride, "--format", "csv")
second = run("features", einride, "--format", "csv")
check("features exits 0", first.returncode == 0, first.stderr)
rows = list(csv.DictReader(io.StringIO(first.stdout)))
header = first.stdout.splitlines()[0].split(",")
check("features header names the 49 features in order", header[4:4 + len(FEATURES)] == FEATURES,
      header)
check("features header starts with frame bookkeeping",
      header[:4] == ["frame", "start_time", "coverage", "complete"], header)
check("features has one row per frame (7 for 400 packets)", len(rows) == 7, len(rows))
complete = [r for r in rows if r["complete"] == "1"]
check("complete frames have full coverage", complete and all(r["coverage"] == "1.0000" for r in complete),
      [r["coverage"] for r in rows])
check("features output is byte-identical from run to run", first.stdout == second.stdout)
only = run("features", einride, "--format", "csv", "--complete-only")
check("--complete-only keeps the complete frames",
      len(only.stdout.splitlines()) - 1 == len(complete), only.stdout[:200])
roi = run("features", einride, "--format", "csv", "--roi-x-min", "-20", "--roi-y-min", "-20",
          "--roi-y-max", "20")
wide = list(csv.DictReader(io.StringIO(roi.stdout)))
check("ROI options change the features",
      roi.returncode == 0 and float(wide[2]["n_echo1"]) > float(rows[2]["n_echo1"]),
      (wide[2]["n_echo1"], rows[2]["n_echo1"]))
table = run("features", veloview)
check("table format prints an aligned header", table.returncode == 0 and table.stdout.split()[0] == "frame",
      table.stderr)

# decode: columns, frame filter, pcap with position packets
dec = run("decode", veloview, "--format", "csv", "--frame", "2")
drows = list(csv.DictReader(io.StringIO(dec.stdout)))
check("decode exits 0", dec.returncode == 0, dec.stderr)
check("decode columns", dec.stdout.splitlines()[0] ==
      "frame,x,y,z,distance,azimuth,elevation,laser,echo,intensity", dec.stdout[:100])
check("--frame keeps one frame", drows and all(r["frame"] == "2" for r in drows), len(drows))
check("decoded points are single-return echo 1", all(r["echo"] == "1" for r in drows))
check("position packets are counted, not errors", "position packets" in dec.stderr and
      "position packets 0," not in dec.stderr, dec.stderr)

# early VLP-16 firmware (product byte 0x21): the host looks ahead, so no packet is lost
old = run("decode", os.path.join(DATA, "rustlidar_strongest_2014_factory0x21.pcap"), "--format", "csv")
check("0x21 VLP-16 decodes every data packet on the host", old.returncode == 0 and
      "data packets 84," in old.stderr and "sensor vlp16" in old.stderr, old.stderr)

# errors: one line naming the file, non-zero exit
with tempfile.TemporaryDirectory() as tmp:
    missing = os.path.join(tmp, "nope.pcap")
    ok, detail = one_line_error(run("features", missing), missing)
    check("missing file: one-line error naming it", ok and "No such file" in detail, detail)
    text = os.path.join(tmp, "notes.txt")
    with open(text, "w") as f:
        f.write("this is not a capture\n" * 10)
    ok, detail = one_line_error(run("decode", text), text)
    check("non-lidar file: one-line error naming it", ok, detail)
    ok, detail = one_line_error(run("features", tmp), tmp)
    check("directory: one-line error naming it", ok, detail)
    empty = os.path.join(tmp, "empty.bin")
    open(empty, "w").close()
    ok, detail = one_line_error(run("features", empty), empty)
    check("empty file: one-line error naming it", ok, detail)
    unreadable = os.path.join(tmp, "secret.pcap")
    with open(unreadable, "wb") as f:
        f.write(open(einride, "rb").read(1206))
    os.chmod(unreadable, 0)
    if os.geteuid() != 0:
        ok, detail = one_line_error(run("features", unreadable), unreadable)
        check("unreadable file: one-line error naming it", ok, detail)
    else:
        print("skip unreadable-file check: running as root, which can read mode-0 files")
hdl = os.path.join(DATA, "rustlidar_hdl32e_first120.pcap")
ok, detail = one_line_error(run("features", hdl), "hdl32e")
check("HDL-32E recording is refused with the detected model", ok, detail)
ok, detail = one_line_error(run("features", einride, "--roi-x-min", "30"), "ROI")
check("an empty ROI is a one-line error", ok, detail)
ok, detail = one_line_error(run("features", veloview, "--port", "9999"), "try --port 2368")
check("wrong port: the error names the port that carries lidar data", ok, detail)
bad = run("features")
check("a usage error exits 2", bad.returncode == 2, bad.returncode)

# issue 13, item 8: bad options and files say what is wrong (one line, no silent exit 0)
beyond = run("decode", einride, "--frame", "7", "--format", "csv")
ok, detail = one_line_error(beyond, "frames 0..6 only")
check("--frame beyond the last frame: one-line error with the range, exit 1",
      ok and beyond.returncode == 1, detail)
negative = run("decode", einride, "--frame", "-1")
first = (negative.stderr.splitlines() or [""])[0]
check("--frame -1: usage error naming the range, exit 2",
      negative.returncode == 2 and "0..4294967295" in first and len(first) < 80, first)
for value in ("nan", "inf", "-1"):
    cut = run("features", einride, "--cut-azimuth", value)
    first = (cut.stderr.splitlines() or [""])[0]
    check("--cut-azimuth %s: usage error about the azimuth, not the ROI" % value,
          cut.returncode == 2 and "--cut-azimuth" in first and "ROI" not in cut.stderr, cut.stderr)
speed = run("replay", einride, "--to", "127.0.0.1:9", "--speed", "nan")
check("replay --speed nan: usage error", speed.returncode == 2 and "--speed" in speed.stderr,
      speed.stderr)
with tempfile.TemporaryDirectory() as tmp:
    odd = os.path.join(tmp, "odd.bin")
    with open(odd, "wb") as f:
        f.write(open(einride, "rb").read(1206 * 3 + 100))
    ok, detail = one_line_error(run("features", odd), "not a multiple of 1206")
    check("odd-size raw file: the error names the size rule", ok and odd in detail, detail)
    # A pcap of link type 105 (IEEE 802.11) holding one record: refused with its name.
    wifi = os.path.join(tmp, "wifi.pcap")
    with open(wifi, "wb") as f:
        f.write(struct.pack("<IHHiIII", 0xA1B2C3D4, 2, 4, 0, 0, 65535, 105))
        f.write(struct.pack("<IIII", 1, 0, 60, 60) + bytes(60))
    ok, detail = one_line_error(run("features", wifi), "link type 105")
    check("unsupported link type: the error names it (IEEE802_11)",
          ok and "IEEE802_11" in detail and wifi in detail, detail)

# simulate: dual output from a single-return recording, then weather on a dual input
with tempfile.TemporaryDirectory() as tmp:
    clear = os.path.join(tmp, "clear.pcap")
    sim = run("simulate", "--in", veloview, "--clear", "--out", clear)
    check("simulate --clear exits 0", sim.returncode == 0 and os.path.exists(clear), sim.stderr)
    check("simulate writes labels beside the pcap", os.path.exists(clear + ".labels.csv"))
    fog = os.path.join(tmp, "fog.pcap")
    sim = run("simulate", "--in", clear, "--fog", "25", "--seed", "3", "--out", fog)
    check("simulate --fog on a dual-return input exits 0", sim.returncode == 0, sim.stderr)
    base = list(csv.DictReader(io.StringIO(run("features", clear, "--format", "csv",
                                                "--complete-only").stdout)))
    foggy = list(csv.DictReader(io.StringIO(run("features", fog, "--format", "csv",
                                                 "--complete-only").stdout)))
    mean = lambda rows, k: sum(float(r[k] or 0) for r in rows) / max(1, len(rows))
    check("fog raises N1 and lowers mean r of echo 1 on a real recording",
          foggy and mean(foggy, "n_echo1") > mean(base, "n_echo1") and
          mean(foggy, "mean_r_echo1") < mean(base, "mean_r_echo1"),
          (mean(base, "n_echo1"), mean(foggy, "n_echo1")))
    again = os.path.join(tmp, "fog2.pcap")
    run("simulate", "--in", clear, "--fog", "25", "--seed", "3", "--out", again)
    check("same input and seed: byte-identical pcap",
          open(fog, "rb").read() == open(again, "rb").read())
    scene = os.path.join(tmp, "scene.pcap")
    sim = run("simulate", "--scene", "crossing_pedestrian", "--frames", "2", "--rain", "20",
              "--return-mode", "strongest", "--out", scene)
    check("simulate --scene exits 0", sim.returncode == 0, sim.stderr)
    for args, word in [(["--scene", "moon", "--frames", "2", "--clear"], "moon"),
                       (["--in", veloview, "--fog", "0"], "MOR"),
                       (["--in", veloview, "--rain", "-3"], "rate"),
                       (["--in", os.path.join(tmp, "none.pcap"), "--clear"], "none.pcap")]:
        bad_out = os.path.join(tmp, "bad.pcap")
        ok, detail = one_line_error(run("simulate", *args, "--out", bad_out), word)
        check("simulate error names '%s' and leaves no file" % word,
              ok and not os.path.exists(bad_out) and not os.path.exists(bad_out + ".labels.csv"),
              detail)
    ok, detail = one_line_error(run("simulate", "--in", veloview, "--clear", "--out",
                                    os.path.join(tmp, "no", "dir.pcap")), "dir.pcap")
    check("simulate into a missing folder is a one-line error", ok, detail)
    spec = os.path.join(tmp, "bad.toml")
    with open(spec, "w") as f:
        f.write('name = "x"\nseed = 1\nreturn_modes = ["dual"]\n')
    ok, detail = one_line_error(run("dataset", "build", spec, "--out", os.path.join(tmp, "ds")),
                                "conditions")
    check("dataset build with a bad spec names the key", ok, detail)

passed = sum(results)
failed = len(results) - passed
print(f"{passed} passed, {failed} failed")
sys.exit(0 if failed == 0 else 1)
