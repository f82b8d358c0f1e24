#!/usr/bin/env python3
"""lidarwx convert end to end: every input format round-trips through VLP-16 packets and
`lidarwx decode`, a sequence becomes complete frames, a real HDL-32E revolution is resampled
the documented way, and each bad input gives its one-line error (docs/convert.md).

Usage: test_convert.py LIDARWX_BINARY TEST_DATA_DIR
Prints 'N passed, N failed' and exits non-zero on any failure.
"""
import csv
import io
import math
import os
import struct
import subprocess
import sys
import tempfile

BIN, DATA = sys.argv[1], sys.argv[2]
results = []

# VLP-16 lasers in packet order: elevation (deg) and vertical offset of the origin (m).
VLP16_ELEVATION = [-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15]
VLP16_OFFSET = [0.0112, -0.0007, 0.0097, -0.0022, 0.0081, -0.0037, 0.0066, -0.0051, 0.0051,
                -0.0066, 0.0037, -0.0081, 0.0022, -0.0097, 0.0007, -0.0112]
TOOLS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "scripts")
sys.path.insert(0, TOOLS)
from hdl32e_to_clouds import HDL32E_ELEVATION, hdl32e_points  # noqa: E402


def run(*args):
    return subprocess.run([BIN, *args], capture_output=True, text=True, timeout=300)


def check(name, condition, detail=""):
    results.append(bool(condition))
    print(("ok   " if condition else "FAIL ") + name + ("" if condition else f": {detail}"))


def one_line_error(proc, must_mention):
    lines = [l for l in proc.stderr.splitlines() if l.strip()]
    return (proc.returncode == 1 and len(lines) == 1 and must_mention in lines[0],
            (proc.returncode, proc.stderr))


def f32(v):
    return struct.unpack("<f", struct.pack("<f", v))[0]


def point(rng, az_deg, el_deg, z0=0.0):
    """x, y, z (float32-exact) at this range, Velodyne azimuth and elevation from (0, 0, z0)."""
    rho = rng * math.cos(math.radians(el_deg))
    return (f32(rho * math.cos(math.radians(az_deg))), f32(-rho * math.sin(math.radians(az_deg))),
            f32(z0 + rng * math.sin(math.radians(el_deg))))


def write_kitti(path, pts):  # pts: (x, y, z, intensity 0..255)
    with open(path, "wb") as f:
        for x, y, z, i in pts:
            f.write(struct.pack("<4f", x, y, z, i / 255.0))


def write_csv(path, pts, header="x,y,z,intensity,ring"):
    with open(path, "w") as f:
        f.write(header + "\n")
        for n, (x, y, z, i) in enumerate(pts):
            f.write(f"{x!r},{y!r},{z!r},{i},{n % 16}\n")


def pcd_header(fields, sizes, types, n, data):
    return (f"# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS {fields}\n"
            f"SIZE {sizes}\nTYPE {types}\nCOUNT {' '.join('1' * len(fields.split()))}\n"
            f"WIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA {data}\n")


def write_pcd_ascii(path, pts):
    with open(path, "w") as f:
        f.write(pcd_header("x y z intensity", "4 4 4 4", "F F F F", len(pts), "ascii"))
        for x, y, z, i in pts:
            f.write(f"{x!r} {y!r} {z!r} {i}\n")


def write_pcd_binary(path, pts):
    # Extra fields around the ones read (a double time, a uint16 ring) test the offsets.
    with open(path, "wb") as f:
        f.write(pcd_header("time x y z intensity ring", "8 4 4 4 1 2", "F F F F U U", len(pts),
                           "binary").encode())
        for n, (x, y, z, i) in enumerate(pts):
            f.write(struct.pack("<d3fBH", 0.001 * n, x, y, z, int(i), n % 16))


def decode(pcap):
    proc = run("decode", pcap, "--format", "csv")
    return proc, list(csv.DictReader(io.StringIO(proc.stdout)))


def features(pcap):
    return list(csv.DictReader(io.StringIO(run("features", pcap, "--format", "csv").stdout)))


# A synthetic cloud on VLP-16 rays: every laser, ranges 2..60 m, azimuths all round.
synthetic = []
for k in range(16):
    for j in range(40):
        rng = 2.0 + 1.45 * j + 0.03 * k
        az = (9.1 * j + 22.7 * k) % 360.0
        synthetic.append((*point(rng, az, VLP16_ELEVATION[k], VLP16_OFFSET[k]), (7 * j + k) % 256))

with tempfile.TemporaryDirectory() as tmp:
    writers = {"kitti.bin": write_kitti, "cloud.csv": write_csv, "ascii.pcd": write_pcd_ascii,
               "binary.pcd": write_pcd_binary}
    pcaps = {}
    for name, write in writers.items():
        src = os.path.join(tmp, name)
        write(src, synthetic)
        out = os.path.join(tmp, name + ".pcap")
        proc = run("convert", src, "--out", out, "--return-mode", "strongest")
        check(f"convert {name} exits 0", proc.returncode == 0 and os.path.exists(out), proc.stderr)
        pcaps[name] = out
        dec, rows = decode(out)
        worst = 0.0
        matched = 0
        for x, y, z, i in synthetic:
            rng = math.sqrt(x * x + y * y + z * z)
            best = min(rows, key=lambda r: (float(r["x"]) - x) ** 2 + (float(r["y"]) - y) ** 2 +
                       (float(r["z"]) - z) ** 2)
            err = math.dist((float(best["x"]), float(best["y"]), float(best["z"])), (x, y, z))
            # The firing azimuth is within 0.115 deg of the point's (half the widest gap between a
            # laser's firings, whole centi-degrees), the distance within 2 mm.
            worst = max(worst, err / (rng * math.radians(0.115) + 0.004))
            matched += int(best["intensity"]) == i
        check(f"{name}: every point decodes within the VLP-16 quantisation, with its intensity",
              dec.returncode == 0 and len(rows) == len(synthetic) and worst <= 1.0 and
              matched == len(synthetic), (len(rows), worst, matched, dec.stderr[-300:]))
    blobs = {name: open(p, "rb").read() for name, p in pcaps.items()}
    check("the four formats of one cloud give byte-identical pcaps",
          len(set(blobs.values())) == 1, {n: len(b) for n, b in blobs.items()})

    frames = features(pcaps["kitti.bin"])
    check("one cloud is one complete frame (between the lead-in and lead-out slivers)",
          [r["complete"] for r in frames] == ["0", "1", "0"] and frames[1]["coverage"] == "1.0000",
          [(r["complete"], r["coverage"]) for r in frames])

    for mode, echo in [("dual", "3"), ("last", "1")]:
        out = os.path.join(tmp, mode + ".pcap")
        proc = run("convert", os.path.join(tmp, "cloud.csv"), "--out", out, "--return-mode", mode)
        dec, rows = decode(out)
        check(f"--return-mode {mode}: every single echo decodes once (echo {echo})",
              proc.returncode == 0 and len(rows) == len(synthetic) and
              {r["echo"] for r in rows} == {echo},
              (proc.stderr, {r["echo"] for r in rows}, len(rows)))

    # A sequence: a directory of clouds sorted by name, one frame each at the chosen rpm.
    seq = os.path.join(tmp, "seq")
    os.mkdir(seq)
    for n, rng in [(2, 12.0), (0, 10.0), (1, 11.0)]:
        write_csv(os.path.join(seq, f"{n:06d}.csv"),
                  [(*point(rng, a * 0.5, -1.0, 0.0007), 50) for a in range(720)])
    open(os.path.join(seq, "README.txt"), "w").write("not a cloud\n")
    out = os.path.join(tmp, "seq.pcap")
    proc = run("convert", seq, "--out", out, "--rpm", "300")
    frames = features(out)
    check("a directory becomes one complete frame per cloud",
          proc.returncode == 0 and [r["complete"] for r in frames] == ["0", "1", "1", "1", "0"],
          (proc.stderr, [r["complete"] for r in frames]))
    dec, rows = decode(out)
    per_frame = {f: {r["distance"] for r in rows if r["frame"] == str(f)} for f in (1, 2, 3)}
    check("the clouds come in name order", per_frame == {1: {"10.000"}, 2: {"11.000"},
                                                         3: {"12.000"}}, per_frame)
    gaps = [float(frames[i + 1]["start_time"]) - float(frames[i]["start_time"]) for i in (1, 2)]
    check("--rpm 300: frames 0.2 s apart", all(abs(g - 0.2) < 0.002 for g in gaps), gaps)

    # Options: the sensor's position and the intensity scale.
    lifted = os.path.join(tmp, "lifted.csv")
    write_csv(lifted, [(x, y, z + 1.73, i) for x, y, z, i in synthetic])
    out = os.path.join(tmp, "lifted.pcap")
    proc = run("convert", lifted, "--out", out, "--sensor-z", "1.73", "--return-mode", "strongest")
    check("--sensor-z moves the origin back to the sensor: same packets as the original",
          proc.returncode == 0 and open(out, "rb").read() == blobs["cloud.csv"], proc.stderr)
    out = os.path.join(tmp, "scaled.pcap")
    proc = run("convert", os.path.join(tmp, "cloud.csv"), "--out", out, "--intensity-max", "510")
    dec, rows = decode(out)
    check("--intensity-max 510 halves the intensities",
          proc.returncode == 0 and
          sorted(int(r["intensity"]) for r in rows) ==
          sorted(int(math.floor(i / 2 + 0.5)) for *_, i in synthetic), proc.stderr)
    check("the summary says how intensities were mapped",
          "intensity 0..255 -> 0..255 (auto)" in run(
              "convert", os.path.join(tmp, "cloud.csv"), "--out", out).stderr)

    # A real HDL-32E revolution (252 deg of it), decoded with the HDL-32E's own geometry by
    # tools/scripts/hdl32e_to_clouds.py (the library does not decode HDL-32E data).
    hdl_pcap = os.path.join(DATA, "rustlidar_hdl32e_first120.pcap")
    source = []  # (range, azimuth, elevation, intensity)
    for az, points in hdl32e_points(hdl_pcap):
        for x, y, z, inten, ring in points:
            source.append((math.sqrt(x * x + y * y + z * z), az, HDL32E_ELEVATION[ring], inten))
    check("HDL-32E: the recording decodes to 32 beams", len({e for _, _, e, _ in source}) == 32,
          len(source))
    hdl_csv = os.path.join(tmp, "hdl32e.csv")
    write_csv(hdl_csv, [(*point(r, a, e), i) for r, a, e, i in source])
    hdl_bin = os.path.join(tmp, "hdl32e.bin")
    write_kitti(hdl_bin, [(*point(r, a, e), i) for r, a, e, i in source])
    out = os.path.join(tmp, "hdl.pcap")
    proc = run("convert", hdl_csv, "--out", out)
    dec, rows = decode(out)
    lasers = sorted({float(r["elevation"]) for r in rows})
    check("HDL-32E: 14 VLP-16 lasers filled (its beams end at +10.67 deg: none for +13, +15)",
          proc.returncode == 0 and lasers == [float(e) for e in range(-15, 12, 2)],
          (proc.stderr, lasers))
    # Each VLP-16 laser takes the one HDL-32E beam 1/3 deg from it; every decoded return
    # must be a source point of that beam at the firing's azimuth and the same range.
    by_beam = {}
    for r, a, e, i in source:
        by_beam.setdefault(e, []).append((a, r, i))
    misses = 0
    for row in rows:
        el = float(row["elevation"])
        beam = min(HDL32E_ELEVATION, key=lambda e: abs(e - el))
        az, dist = float(row["azimuth"]), float(row["distance"])
        # 0.125 deg: a spare point fills an empty neighbouring firing up to 0.55 of a gap away.
        if not any(abs((a - az + 180) % 360 - 180) <= 0.125 and abs(r - dist) <= 0.006 and
                   i == int(row["intensity"]) for a, r, i in by_beam[beam]):
            misses += 1
    # The HDL-32E recorded strongest returns only: one echo per firing, so every dual pair
    # must be identical (echo 3). A second echo would be a neighbouring source firing.
    check("HDL-32E: a single-return source gives identical dual pairs, no invented echoes",
          rows and {r["echo"] for r in rows} == {"3"}, sorted({r["echo"] for r in rows}))
    eligible = sum(len(by_beam[min(HDL32E_ELEVATION, key=lambda e: abs(e - v))])
                   for v in range(-15, 12, 2))
    check("HDL-32E: every return is a source point of the nearest beam, nothing invented",
          misses == 0 and rows, (misses, len(rows)))
    # The HDL-32E fires every 0.195 deg, a VLP-16 laser every 0.199 deg at 600 rpm: nearly
    # every source point of the 14 beams has a firing of its own.
    check("HDL-32E: at least 90 % of the points on those beams survive",
          0.90 * eligible <= len(rows) <= eligible, (len(rows), eligible))
    frames = features(out)
    check("HDL-32E: the converted revolution is one complete frame",
          [r["complete"] for r in frames] == ["0", "1", "0"], [r["complete"] for r in frames])
    check("HDL-32E: KITTI .bin (reflectance 0..1) and CSV (0..255) give the same packets",
          run("convert", hdl_bin, "--out", out + ".bin.pcap").returncode == 0 and
          open(out + ".bin.pcap", "rb").read() == open(out, "rb").read())
    # The script's own output: one partial revolution (the file holds no cut at 180 deg)
    # that converts like the test's cloud. Not to the same bytes: the script writes 0.1 mm
    # text, and a point exactly halfway between two firings (both azimuths whole
    # centi-degrees) goes to either, so a few firings differ.
    clouds = os.path.join(tmp, "hdl_clouds")
    tool = subprocess.run([sys.executable, os.path.join(TOOLS, "hdl32e_to_clouds.py"), hdl_pcap,
                           clouds, "--partial"], capture_output=True, text=True)
    proc = run("convert", clouds, "--out", out + ".tool.pcap")
    _, tool_rows = decode(out + ".tool.pcap")
    check("tools/scripts/hdl32e_to_clouds.py --partial: one cloud, converting to the same returns",
          tool.returncode == 0 and os.listdir(clouds) == ["000000.csv"] and
          abs(len(tool_rows) - len(rows)) <= len(rows) // 200, (tool.stderr, proc.stderr,
                                                                len(tool_rows), len(rows)))
    none = subprocess.run([sys.executable, os.path.join(TOOLS, "hdl32e_to_clouds.py"), hdl_pcap,
                           os.path.join(tmp, "hdl_none")], capture_output=True, text=True)
    check("tools/scripts/hdl32e_to_clouds.py without --partial: no complete revolution in 252 deg",
          none.returncode == 0 and "0 revolutions" in none.stdout, none.stdout + none.stderr)
    cls = run("classify", out)
    check("HDL-32E: classify reads the converted recording",
          cls.returncode == 0 and len(cls.stdout.splitlines()) >= 2, cls.stderr)

    # Bad inputs: one line naming the file and the reason, exit 1, no output file.
    def bad(name, content, binary=False):
        path = os.path.join(tmp, name)
        with open(path, "wb" if binary else "w") as f:
            f.write(content)
        return path

    pcd_ok = pcd_header("x y z intensity", "4 4 4 4", "F F F F", 2, "ascii")
    cases = [
        (os.path.join(tmp, "missing.bin"), "No such file"),
        (bad("odd.bin", b"\0" * 17, True), "not a multiple of 16"),
        (bad("noint.csv", "x,y,z\n1,2,3\n"), "no column 'intensity'"),
        (bad("text.csv", "x,y,z,intensity\n1,2,3,4\n5,six,7,8\n"), "line 3: 'six' in column y"),
        (bad("short.csv", "x,y,z,intensity\n1,2,3\n"), "line 2"),
        (bad("noz.pcd", pcd_ok.replace("FIELDS x y z intensity", "FIELDS x y q intensity")),
         "FIELDS has no z"),
        (bad("nofields.pcd", pcd_ok.replace("FIELDS x y z intensity\n", "")), "missing FIELDS"),
        (bad("lzf.pcd", pcd_ok.replace("ascii", "binary_compressed") + "xx"), "binary_compressed"),
        (bad("cut.pcd", pcd_ok.replace("ascii", "binary") + "abc"), "binary data holds 3 bytes"),
        (bad("word.pcd", pcd_ok + "1 2 3 4\n1 2 x 4\n"), "'x' in field z"),
        (bad("sky.csv", "x,y,z,intensity\n1,0,5,10\n2,0,9,10\n"), "field of view"),
        (bad("empty.csv", "x,y,z,intensity\n"), "no points"),
        (bad("cloud.ply", "ply\n"), "unknown point-cloud format"),
    ]
    for path, reason in cases:
        out = os.path.join(tmp, "bad.pcap")
        ok, detail = one_line_error(run("convert", path, "--out", out), path)
        check(f"{os.path.basename(path)}: one-line error naming the file: {reason}",
              ok and reason in detail[1] and not os.path.exists(out), detail)
    empty_dir = os.path.join(tmp, "nothing")
    os.mkdir(empty_dir)
    ok, detail = one_line_error(run("convert", empty_dir, "--out", os.path.join(tmp, "x.pcap")),
                                empty_dir)
    check("a directory without clouds: one-line error", ok and "holds no" in detail[1], detail)
    # The first bad file of a sequence stops the conversion with its own name.
    write_csv(os.path.join(seq, "000003.csv"), [(1.0, 0.0, 40.0, 1)])
    ok, detail = one_line_error(run("convert", seq, "--out", os.path.join(tmp, "y.pcap")),
                                "000003.csv")
    check("a bad file inside a sequence is named", ok and not os.path.exists(os.path.join(tmp, "y.pcap")),
          detail)
    for args in ([os.path.join(tmp, "cloud.csv")],
                 [os.path.join(tmp, "cloud.csv"), "--out", "o.pcap", "--rpm", "100"],
                 [os.path.join(tmp, "cloud.csv"), "--out", "o.pcap", "--elevation-tolerance", "2"],
                 [os.path.join(tmp, "cloud.csv"), "--out", "o.pcap", "--intensity-max", "zero"],
                 [os.path.join(tmp, "cloud.csv"), "--out", "o.pcap", "--min-range", "9",
                  "--max-range", "5"]):
        proc = run("convert", *args)
        check("usage error exits 2: " + " ".join(args[1:]), proc.returncode == 2,
              (proc.returncode, proc.stderr))

passed = sum(results)
failed = len(results) - passed
print(f"{passed} passed, {failed} failed")
sys.exit(0 if failed == 0 else 1)
