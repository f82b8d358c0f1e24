#!/usr/bin/env python3
"""The shipped models through the command-line tool: lidarwx classify with the defaults and
with model files, refusal of mismatched and corrupted models, and the generated headers.

Usage: test_models.py LIDARWX_BINARY TEST_DATA_DIR PROJECT_DIR
"""
import csv
import io
import os
import subprocess
import sys
import tempfile

BIN, DATA, ROOT = sys.argv[1], sys.argv[2], sys.argv[3]
results = []


def run(*args):
    return subprocess.run([BIN, *args], capture_output=True, text=True, timeout=120)


def check(name, condition, detail=""):
    results.append(bool(condition))
    print(("ok   " if condition else "FAIL ") + name + ("" if condition else f": {detail}"))


COLUMNS = ["frame", "start_time", "complete", "class", "confidence", "p_clear", "p_rain",
           "p_fog", "score_clear", "score_rain", "score_fog", "mor_m", "rain_mm_h",
           "mor_low_m", "mor_high_m", "rain_low_mm_h", "rain_high_mm_h",
           "assessable", "novelty_reason", "novelty_distance", "novelty_feature"]
einride = os.path.join(DATA, "einride_strongest_400pkts.bin")
dual_model = os.path.join(ROOT, "models", "vlp16_dual.lwxm")
strongest_model = os.path.join(ROOT, "models", "vlp16_strongest.lwxm")

with tempfile.TemporaryDirectory() as tmp:
    # A dual-return recording in dense fog, and the same recording clear.
    fog = os.path.join(tmp, "fog.pcap")
    clear = os.path.join(tmp, "clear.pcap")
    check("simulate fog", run("simulate", "--in", einride, "--fog", "25", "--out", fog).returncode == 0)
    check("simulate clear", run("simulate", "--in", einride, "--clear", "--out", clear).returncode == 0)

    out = run("classify", fog)
    check("classify with the shipped model exits 0", out.returncode == 0, out.stderr)
    rows = list(csv.DictReader(io.StringIO(out.stdout)))
    check("classify prints the documented columns", out.stdout.splitlines()[0].split(",") == COLUMNS,
          out.stdout.splitlines()[:1])
    features = run("features", fog, "--format", "csv")
    check("one row per frame, as lidarwx features",
          len(rows) == len(features.stdout.splitlines()) - 1 and len(rows) > 3, len(rows))
    check("classes are clear, rain, fog or not_assessable",
          all(r["class"] in ("clear", "rain", "fog", "not_assessable") for r in rows))
    check("not_assessable exactly when the novelty check says so",
          all((r["class"] == "not_assessable") == (r["assessable"] == "0") for r in rows))
    for r in (r for r in rows if r["assessable"] == "1"):
        p = [float(r["p_clear"]), float(r["p_rain"]), float(r["p_fog"])]
        if abs(sum(p) - 1.0) > 1e-3 or abs(float(r["confidence"]) - max(p)) > 1e-4:
            check("probabilities sum to 1 and the confidence is the largest", False, r)
            break
        scores = [float(r["score_clear"]), float(r["score_rain"]), float(r["score_fog"])]
        if ["clear", "rain", "fog"][scores.index(max(scores))] != r["class"]:
            check("the class is the largest score", False, r)
            break
    else:
        check("probabilities, confidence and class are consistent", True)
    fog_rows = [r for r in rows if r["complete"] == "1"]
    check("dense fog on a real recording: complete frames called fog",
          fog_rows and all(r["class"] == "fog" for r in fog_rows), [r["class"] for r in fog_rows])
    check("fog frames carry a MOR estimate", all(r["mor_m"] != "" for r in fog_rows if r["class"] == "fog"))
    called_fog = [r for r in fog_rows if r["class"] == "fog"]
    check("fog frames carry a MOR interval around the point value",
          called_fog and all(int(r["mor_low_m"]) <= int(r["mor_m"]) <= int(r["mor_high_m"])
                             and int(r["mor_low_m"]) < int(r["mor_high_m"]) for r in called_fog),
          [(r["mor_low_m"], r["mor_m"], r["mor_high_m"]) for r in called_fog[:3]])
    explicit = run("classify", fog, "--model", dual_model)
    check("--model with the shipped file gives the same rows", explicit.stdout == out.stdout)

    # No weather alarm on the real clear recordings, as recorded (strongest return) and
    # seen as dual return (docs/model-card.md).
    for name in ("einride_strongest_400pkts.bin", "veloview_strongest_20hz_first400.pcap"):
        got = list(csv.DictReader(io.StringIO(run("classify", os.path.join(DATA, name)).stdout)))
        called = [r["class"] for r in got if r["complete"] == "1"]
        check("real clear recording %s, strongest return: every complete frame clear" % name,
              called and all(c == "clear" for c in called), called)
    for name in ("einride_strongest_400pkts.bin", "veloview_strongest_20hz_first400.pcap"):
        dual = os.path.join(tmp, name + ".dual.pcap")
        run("simulate", "--in", os.path.join(DATA, name), "--clear", "--out", dual)
        got = list(csv.DictReader(io.StringIO(run("classify", dual).stdout)))
        called = [r["class"] for r in got if r["complete"] == "1"]
        check("real clear recording %s: every complete frame clear" % name,
              called and all(c == "clear" for c in called), called)

    # Issue 12: a recording unlike the training data is not assessable, never a confident
    # class. A broken range measurement (every firing a return at a pseudo-random range, so
    # every return isolated) lies far outside every trained isolated-return count.
    def rewrite_returns(change):
        raw = bytearray(open(einride, "rb").read())
        for at in range(0, len(raw), 1206):
            for block in range(12):
                base = at + block * 100
                if raw[base:base + 2] != b"\xff\xee":
                    continue
                for k in range(32):
                    change(raw, base + 4 + 3 * k)
        return bytes(raw)

    state = [12345]
    def scramble_range(raw, ret):
        state[0] = (state[0] * 1103515245 + 12345) % 2**31  # a fixed LCG: repeatable bytes
        distance = 250 + state[0] % 29750  # 0.5 .. 60 m in 2 mm units
        raw[ret], raw[ret + 1] = distance & 255, distance >> 8
    scrambled = os.path.join(tmp, "einride_scrambled_range.bin")
    open(scrambled, "wb").write(rewrite_returns(scramble_range))
    got = [r for r in csv.DictReader(io.StringIO(run("classify", scrambled).stdout))
           if r["complete"] == "1"]
    check("scrambled ranges: every complete frame not assessable, confidence 0, no quantities",
          got and all(r["class"] == "not_assessable" and float(r["confidence"]) == 0.0 and
                      r["mor_m"] == "" and r["rain_mm_h"] == "" and r["novelty_reason"] != "none"
                      for r in got),
          [(r["class"], r["novelty_reason"], r["novelty_distance"]) for r in got])

    # Every intensity saturated at 255, as a sensor with another intensity scale: the shipped
    # models decide on isolated-return counts, so this must never raise a weather class.
    def saturate(raw, ret):
        if raw[ret] or raw[ret + 1]:  # a return: distance not 0
            raw[ret + 2] = 255
    saturated = os.path.join(tmp, "einride_intensity255.bin")
    open(saturated, "wb").write(rewrite_returns(saturate))
    got = [r for r in csv.DictReader(io.StringIO(run("classify", saturated).stdout))
           if r["complete"] == "1"]
    check("intensities all 255: every complete frame clear or not assessable, never rain or fog",
          got and all(r["class"] in ("clear", "not_assessable") for r in got),
          [(r["class"], r["novelty_reason"], r["novelty_distance"]) for r in got])

    # Issue 12: the shipped models read no intensity (intensity-free feature set, class and
    # regression heads): another sensor's intensity calibration cannot move a decision. Every
    # intensity byte replaced by a pseudo-random one must leave every decision, score,
    # quantity and novelty distance as it was, in both return modes.
    def random_intensity(raw, ret):
        state[0] = (state[0] * 1103515245 + 12345) % 2**31
        raw[ret + 2] = state[0] >> 16 & 255
    decision_columns = [c for c in COLUMNS if c not in ("frame", "start_time")]
    def decisions(path, *extra):
        return [[r[c] for c in decision_columns]
                for r in csv.DictReader(io.StringIO(run("classify", path, *extra).stdout))]
    reshuffled = os.path.join(tmp, "einride_random_intensity.bin")
    open(reshuffled, "wb").write(rewrite_returns(random_intensity))
    before, after = decisions(einride), decisions(reshuffled)
    check("strongest: random intensity bytes leave every decision and quantity unchanged",
          before and before == after, (before[:1], after[:1]))
    fog_strongest = os.path.join(tmp, "fog_strongest.pcap")
    run("simulate", "--in", einride, "--fog", "40", "--return-mode", "strongest", "--out",
        fog_strongest)
    fog_raw = os.path.join(tmp, "fog_strongest_random_intensity.pcap")
    raw = bytearray(open(fog_strongest, "rb").read())
    # pcap: 24-byte file header, 16-byte record headers, 42 bytes of Ethernet/IPv4/UDP.
    at = 24
    while at + 16 <= len(raw):
        length = int.from_bytes(raw[at + 8:at + 12], "little")
        payload = at + 16 + 42
        if length == 42 + 1206:
            for block in range(12):
                base = payload + block * 100
                if raw[base:base + 2] == b"\xff\xee":
                    for k in range(32):
                        random_intensity(raw, base + 4 + 3 * k)
        at += 16 + length
    open(fog_raw, "wb").write(raw)
    before, after = decisions(fog_strongest), decisions(fog_raw)
    check("strongest fog: random intensity bytes leave every decision and quantity unchanged",
          before and before == after and any(r[decision_columns.index("class")] == "fog" for r in before),
          (before[:1], after[:1]))

    # Scenes the model has not seen (a seed outside the dataset spec), one per condition:
    # at most one wrong complete frame in six.
    for scene in ("inner_city", "roof_mount"):
        for args, truth in ((["--clear"], "clear"), (["--rain", "30"], "rain"),
                            (["--fog", "40"], "fog")):
            path = os.path.join(tmp, "%s_%s.pcap" % (scene, truth))
            run("simulate", "--scene", scene, "--frames", "6", "--seed", "4242", *args,
                "--out", path)
            got = [r["class"] for r in csv.DictReader(io.StringIO(run("classify", path).stdout))
                   if r["complete"] == "1"]
            check("unseen %s in %s: called %s" % (scene, truth, truth),
                  len(got) >= 5 and sum(c != truth for c in got) <= 1, got)

    # Refusals: one-line errors naming the reason.
    wrong = run("classify", fog, "--model", strongest_model)
    check("a strongest-return model is refused on dual-return data",
          wrong.returncode == 1 and "return mode" in wrong.stderr, wrong.stderr)
    data = bytearray(open(dual_model, "rb").read())
    data[300] ^= 0x01
    corrupt = os.path.join(tmp, "corrupt.lwxm")
    open(corrupt, "wb").write(data)
    bad = run("classify", fog, "--model", corrupt)
    check("a corrupted model is refused (CRC)", bad.returncode == 1 and "CRC" in bad.stderr.upper(),
          bad.stderr)
    short = os.path.join(tmp, "short.lwxm")
    open(short, "wb").write(bytes(data[:100]))
    bad = run("classify", fog, "--model", short)
    check("a truncated model is refused", bad.returncode == 1 and "short" in bad.stderr, bad.stderr)
    # issue 13, item 4: every command that takes a model: a directory, a missing, an
    # unreadable, an empty and a truncated file give one line naming the file and the
    # reason, exit 1 (never an abort).
    empty = os.path.join(tmp, "empty.lwxm")
    open(empty, "wb").close()
    unreadable = os.path.join(tmp, "secret.lwxm")
    open(unreadable, "wb").write(open(dual_model, "rb").read())
    os.chmod(unreadable, 0)
    bad_models = [(tmp, "is a directory"), (os.path.join(tmp, "none.lwxm"), "No such file"),
                  (empty, "empty file"), (short, "too short")]
    if os.geteuid() != 0:
        bad_models.append((unreadable, "Permission denied"))
    commands = [("classify", lambda m: ["classify", fog, "--model", m]),
                ("model-header", lambda m: ["model-header", m, "--name", "X", "--out",
                                            os.path.join(tmp, "x.hpp")])]
    if run("eval", "--help").returncode == 0:
        commands.append(("eval", lambda m: ["eval", "--model", m, "--data", tmp]))
    for path, reason in bad_models:
        for name, args in commands:
            r = run(*args(path))
            lines = [l for l in r.stderr.splitlines() if l.strip()]
            check("%s --model %s: one line naming the file and '%s', exit 1"
                  % (name, os.path.basename(path), reason),
                  r.returncode == 1 and len(lines) == 1 and path in lines[0] and
                  reason in lines[0], (r.returncode, r.stderr))
    roi = run("classify", fog, "--roi-x-max", "15")
    check("no shipped model for another ROI: the error says so",
          roi.returncode == 1 and "ROI" in roi.stderr, roi.stderr)

    # Generated headers equal the committed ones.
    for mode, name in (("dual", "Vlp16Dual"), ("strongest", "Vlp16Strongest")):
        header = os.path.join(tmp, mode + ".hpp")
        gen = subprocess.run([BIN, "model-header", "models/vlp16_%s.lwxm" % mode, "--name", name,
                              "--out", header], cwd=ROOT, capture_output=True, text=True)
        committed = open(os.path.join(ROOT, "include", "lidarwx", "models", "vlp16_%s.hpp" % mode)).read()
        check("include/lidarwx/models/vlp16_%s.hpp is up to date" % mode,
              gen.returncode == 0 and open(header).read() == committed, gen.stderr)
    bad = run("model-header", corrupt, "--name", "X", "--out", os.path.join(tmp, "x.hpp"))
    check("model-header refuses a corrupted file and writes nothing",
          bad.returncode == 1 and not os.path.exists(os.path.join(tmp, "x.hpp")), bad.stderr)

# train and eval on a small dataset: the paper's table, the filters, the PNG.
with tempfile.TemporaryDirectory() as tmp:
    spec = os.path.join(tmp, "spec.toml")
    with open(spec, "w") as f:
        f.write('name = "t"\nseed = 7\nreturn_modes = ["dual"]\n[conditions]\nclear = true\n'
                'fog_mor_m = [30, 120]\nrain_mm_h = [20, 55]\n')
        for i, (scene, split) in enumerate([("empty_road", "train"), ("inner_city", "train"),
                                            ("traffic_jam", "train"), ("empty_road", "test")]):
            f.write('[[sources]]\nname = "s%d"\nscene = "%s"\nframes = 3\nsplit = "%s"\n'
                    % (i, scene, split))
    data = os.path.join(tmp, "ds")
    built = run("dataset", "build", spec, "--out", data)
    check("dataset build of a small spec", built.returncode == 0, built.stderr)
    if run("train", "--help").returncode == 0:  # the trainer is built on this host
        model = os.path.join(tmp, "m.lwxm")
        trained = run("train", "--data", data, "--classifier", "best", "--out", model)
        check("train --classifier best writes a model", trained.returncode == 0 and
              "chosen:" in trained.stdout, trained.stdout + trained.stderr)
        png = os.path.join(tmp, "c.png")
        full = run("eval", "--model", model, "--data", data, "--png", png)
        check("eval prints the table for the model and the kNN baseline",
              full.returncode == 0 and full.stdout.count("mean IoU") == 2 and
              "kNN baseline, k = 10" in full.stdout and "calibration error" in full.stdout,
              full.stdout + full.stderr)
        check("eval lists the errors by source and condition",
              "errors by source and condition" in full.stdout, full.stdout)
        check("eval writes a PNG", os.path.exists(png) and open(png, "rb").read(8) == b"\x89PNG\r\n\x1a\n")
        rows = list(csv.DictReader(open(os.path.join(data, "dual", "frames.csv"))))
        test = [r for r in rows if r["split"] == "test" and r["complete"] == "1"]
        kept = [r for r in test if not (r["condition"] == "fog" and float(r["mor_m"]) > 60)
                and not (r["condition"] == "rain" and float(r["rain_mm_h"]) < 55)]
        sub = run("eval", "--model", model, "--data", data, "--fog-max-mor", "60",
                  "--rain-min-rate", "55")
        first = sub.stdout.splitlines()[0] if sub.stdout else ""
        check("eval --fog-max-mor/--rain-min-rate keep only those levels (%d of %d frames)"
              % (len(kept), len(test)),
              sub.returncode == 0 and first.startswith("test frames: %d " % len(kept)) and
              full.stdout.startswith("test frames: %d " % len(test)) and len(kept) < len(test),
              first)

passed = sum(results)
failed = len(results) - passed
print(f"{passed} passed, {failed} failed")
sys.exit(0 if failed == 0 else 1)
