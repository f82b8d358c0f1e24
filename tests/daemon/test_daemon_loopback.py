#!/usr/bin/python3
"""lidarwxd end to end on loopback: simulated weather recordings replayed over UDP with
`lidarwx replay`, the daemon writing a candump log, the log decoded with docs/lidarwx.dbc.

Usage: test_daemon_loopback.py LIDARWXD LIDARWX [CASE...]
Cases: config, files, filter, pipe, full, sighup, weather, timeout, loss, loss_from_start,
flood (default: all).
Expected behaviour comes from docs/can.md, docs/daemon.md and weather_status.hpp.
"""
import os
import random
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tools", "scripts"))
import can_timeline  # noqa: E402
import pcap_concat  # noqa: E402

DBC = os.path.join(ROOT, "docs", "lidarwx.dbc")
FAILURES = []


def check(cond, msg):
    print(("ok   " if cond else "FAIL ") + msg, flush=True)
    if not cond:
        FAILURES.append(msg)


class Daemon:
    def __init__(self, exe, work, name, extra=()):
        self.log = os.path.join(work, name + ".candump")
        self.err_path = os.path.join(work, name + ".stderr")
        self.err = open(self.err_path, "w")
        self.proc = subprocess.Popen([exe, "--udp", "127.0.0.1:0", "--candump-log", self.log,
                                      "--max-runtime-s", "120", *extra],
                                     stderr=self.err)
        deadline = time.time() + 5
        self.port = None
        while time.time() < deadline and self.port is None:
            m = re.search(r"listening on [0-9.]+:(\d+)", open(self.err_path).read())
            if m:
                self.port = int(m.group(1))
            time.sleep(0.02)
        if self.port is None:
            raise RuntimeError("lidarwxd did not start: " + open(self.err_path).read())

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        rc = self.proc.wait(timeout=10)
        self.err.close()
        text = open(self.err_path).read()
        return rc, text, parse_counters(text)


def parse_counters(text):
    """Exit counters as "group.key" (and "candump_log PATH.key" for each log)."""
    counters = {}
    for group, name, body in re.findall(
            r"^lidarwxd: (udp|decode|task|candump_log|executive)(?: ([^:]+))?: (.*)$", text, re.M):
        for k, v in re.findall(r"(\w+)=(-?\d+)", body):
            counters[group + "." + k] = int(v)
            if name:
                counters[group + " " + name + "." + k] = int(v)
    return counters


def simulate(lidarwx, work, name, weather, frames, seed):
    out = os.path.join(work, name + ".pcap")
    subprocess.run([lidarwx, "simulate", "--scene", "empty_road", "--frames", str(frames),
                    *weather, "--return-mode", "dual", "--seed", str(seed), "--out", out],
                   check=True, capture_output=True)
    return out


def replay(lidarwx, path, port, speed=1.0, wait=True):
    args = [lidarwx, "replay", path, "--to", f"127.0.0.1:{port}", "--speed", str(speed)]
    if wait:
        r = subprocess.run(args, check=True, capture_output=True, text=True)
        t_end = time.time()
        # The replay's own first send: its end minus the duration it reports (process
        # start-up and file reading, slow on a loaded machine, do not count).
        m = re.search(r"at speed [0-9.]+ in ([0-9.]+) s", r.stdout + r.stderr)
        return t_end - float(m.group(1)) if m else None
    return subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def common_frame_checks(frames, label):
    check(len(frames) > 5, f"{label}: status frames in the log ({len(frames)})")
    for ok, what in can_timeline.contract_checks(frames):
        check(ok, f"{label}: {what}")
    dts = [q["t"] - p["t"] for p, q in zip(frames, frames[1:])]
    mean = sum(dts) / len(dts)
    # Frame-synchronous status (docs/can.md): one per revolution at 600 rpm, intervals
    # between half and one and a half cycles (plus one 10 ms executive step); on the wire
    # the lower bound gives way by what two steps' compute times differ (1 ms, 5 ms under
    # the sanitizers).
    low = 0.045 if os.environ.get("LIDARWX_SANITIZED") == "1" else 0.049
    check(0.095 <= mean <= 0.105 and all(low <= d <= 0.165 for d in dts),
          f"{label}: cycle 100 ms (mean {mean * 1000:.1f} ms, min {min(dts) * 1000:.1f}, "
          f"max {max(dts) * 1000:.1f})")


def case_weather(lidarwxd, lidarwx, work):
    clear = simulate(lidarwx, work, "clear", ["--clear"], 15, 1)
    fog = simulate(lidarwx, work, "fog", ["--fog", "30"], 25, 2)
    joined = os.path.join(work, "clear_fog.pcap")
    header, recs, segments = pcap_concat.concat([clear, fog])
    pcap_concat.write_pcap(joined, header, recs)
    fog_start = segments[1][1] / 1e6
    d = Daemon(lidarwxd, work, "weather")
    t_replay = replay(lidarwx, joined, d.port, speed=1.0)
    check(t_replay is not None, "weather: replay reports its duration")
    time.sleep(0.3)
    rc, text, c = d.stop()
    check(rc == 0, f"weather: daemon exits 0 on SIGTERM (rc {rc})")
    frames, diag = can_timeline.decode_log(d.log, DBC)
    common_frame_checks(frames, "weather")
    check(all(f["crc_ok"] for f in diag) and len(diag) > 5, "weather: diagnostics frames' E2E CRC")
    first_valid = next((i for i, f in enumerate(frames) if f["state"] == "Valid"), None)
    check(first_valid is not None, "weather: the state reaches Valid")
    if first_valid is None:
        return
    check(all(f["state"] in ("Init", "SensorTimeout") for f in frames[:first_valid]),
          "weather: only Init / SensorTimeout before the first class")
    check(all(not f["valid"] for f in frames[:first_valid]),
          "weather: WeatherValid 0 until the first class")
    # Class sequence over the valid frames: changes no faster than the hysteresis allows
    # (at least enter_frames = 3 frames of 100 ms between two changes).
    valid = [f for f in frames if f["valid"]]
    changes = [(q["t"], q["weather"]) for p, q in zip(valid, valid[1:]) if p["weather"] != q["weather"]]
    spacing = [b[0] - a[0] for a, b in zip(changes, changes[1:])]
    check(all(s >= 0.25 for s in spacing), f"weather: class changes spaced by >= 3 frames {spacing}")
    check(valid[0]["weather"] == "Clear", f"weather: starts Clear ({valid[0]['weather']})")
    fog_frames = [f for f in valid if f["weather"] == "Fog"]
    check(bool(fog_frames), "weather: the fog segment is reported as Fog")
    if fog_frames:
        latency = fog_frames[0]["t"] - (t_replay + fog_start)
        # >= 3 complete fog frames (300 ms, minus a little replay timing slack); <= 3 frames
        # + the partial frame at the seam + one status cycle + one step + 40 ms slack.
        # Under the sanitizers the replay's exit (the leak check) comes late, so its start,
        # reckoned back from the exit, looks late too: only the upper bound holds there.
        low = 0.0 if os.environ.get("LIDARWX_SANITIZED") == "1" else 0.28
        check(low <= latency <= 0.55, f"weather: Fog entry latency {latency * 1000:.0f} ms "
                                      f"(3-frame hysteresis: {low:.2f}..0.55 s)")
        check(all(f["weather"] == "Fog" for f in valid if f["t"] >= fog_frames[0]["t"]),
              "weather: stays Fog to the end (leave needs 30 frames)")
        check(all(f["mor"] is not None and 10 <= f["mor"] <= 100 for f in fog_frames),
              f"weather: MOR available in Fog, near 30 m ({fog_frames[-1]['mor']} m)")
        check(all(f["quantities_crc_ok"] and f["mor_low"] is not None
                  and f["mor_low"] <= f["mor"] <= f["mor_high"] for f in fog_frames),
              f"weather: LidarWxQuantities after each Fog status, its MOR interval around the "
              f"MOR ({[(f['mor_low'], f['mor'], f['mor_high']) for f in fog_frames[-2:]]})")
    check(c.get("task.frames_classified", 0) >= 35,
          f"weather: frames classified ({c.get('task.frames_classified')})")
    check(c.get("task.status_frames_sent") == len(frames),
          f"weather: status frames counted = logged ({c.get('task.status_frames_sent')} vs {len(frames)})")
    check(c.get("task.quantities_frames_sent") == len(frames),
          f"weather: one quantities frame per status ({c.get('task.quantities_frames_sent')})")
    check(c.get("udp.received") == len(recs) and c.get("decode.data_packets") == len(recs),
          f"weather: every packet received and decoded ({c.get('udp.received')} of {len(recs)})")
    for group in ("udp.", "decode.", "task.", "candump_log.", "executive."):
        check(any(k.startswith(group) for k in c), f"weather: exit counters include {group}*")


def case_timeout(lidarwxd, lidarwx, work):
    clear = simulate(lidarwx, work, "clear_long", ["--clear"], 40, 3)
    d = Daemon(lidarwxd, work, "timeout", ["--timeout-ms", "300"])
    rp = replay(lidarwx, clear, d.port, speed=1.0, wait=False)
    time.sleep(1.5)
    rp.send_signal(signal.SIGKILL)  # the sensor stops mid-recording
    rp.wait()
    t_stop = time.time()
    time.sleep(1.0)
    rc, text, c = d.stop()
    frames, _ = can_timeline.decode_log(d.log, DBC)
    common_frame_checks(frames, "timeout")
    before = [f for f in frames if f["t"] < t_stop - 0.05]
    check(any(f["state"] == "Valid" for f in before), "timeout: Valid while packets flow")
    after = [f for f in frames if f["t"] >= t_stop - 0.05]
    first_to = next((f for f in after if f["state"] == "SensorTimeout"), None)
    check(first_to is not None, "timeout: SensorTimeout after the packets stop")
    if first_to:
        dt = first_to["t"] - t_stop
        # timeout 300 ms + one status cycle (100 ms) + step and scheduling slack.
        check(0.2 <= dt <= 0.3 + 0.1 + 0.03,
              f"timeout: SensorTimeout {dt * 1000:.0f} ms after the stop (timeout 300 + 1 cycle)")
        check(all(f["state"] == "SensorTimeout" for f in after if f["t"] >= first_to["t"]),
              "timeout: stays SensorTimeout")


def case_loss(lidarwxd, lidarwx, work):
    clear = simulate(lidarwx, work, "clear_a", ["--clear"], 15, 4)
    clear2 = simulate(lidarwx, work, "clear_b", ["--clear"], 25, 5)
    header, recs, segments = pcap_concat.concat([clear, clear2])
    start_b = segments[1][1]
    lossy = pcap_concat.drop(recs, 0.2, start_b, 10**12, seed=7)
    path = os.path.join(work, "lossy.pcap")
    pcap_concat.write_pcap(path, header, lossy)
    kept_b = len(lossy) - segments[0][3]
    check(0.15 < 1 - kept_b / segments[1][3] < 0.25,
          "loss: about 20 % of the second segment's packets dropped")
    d = Daemon(lidarwxd, work, "loss")
    t_replay = replay(lidarwx, path, d.port, speed=1.0)
    rc, text, c = d.stop()
    frames, diag = can_timeline.decode_log(d.log, DBC)
    common_frame_checks(frames, "loss")
    t_loss = t_replay + start_b / 1e6
    degraded = [f for f in frames if f["state"] == "DegradedInput"]
    check(bool(degraded), "loss: DegradedInput appears with 20 % packet loss")
    check(all(f["t"] >= t_loss for f in degraded), "loss: ... only after the loss starts")
    check(all(f["valid"] for f in degraded), "loss: WeatherValid stays 1 in DegradedInput")
    if degraded:
        t0, t1 = degraded[0]["t"], degraded[-1]["t"]
        classified = [x["v16a"] for x in diag if x["page"] == 2 and t0 <= x["t"] <= t1 + 0.05]
        check(len(classified) >= 2 and classified[-1] > classified[0],
              f"loss: FramesClassified (diag page 2) increases during DegradedInput {classified}")
    check(c.get("decode.missing_packets", 0) > 0.1 * segments[1][3],
          f"loss: missing packets counted ({c.get('decode.missing_packets')})")


def case_loss_from_start(lidarwxd, lidarwx, work):
    # Issue 13: with 10 % of the packets lost from the first one, every frame is incomplete;
    # the status must say DegradedInput within 1 s, with no weather (no frame of evidence).
    clear = simulate(lidarwx, work, "clear_lossy", ["--clear"], 20, 6)
    header, recs, segments = pcap_concat.concat([clear])
    lossy = pcap_concat.drop(recs, 0.1, 0, 10**12, seed=11)
    path = os.path.join(work, "lossy_from_start.pcap")
    pcap_concat.write_pcap(path, header, lossy)
    d = Daemon(lidarwxd, work, "loss_from_start")
    t_replay = replay(lidarwx, path, d.port, speed=1.0)
    rc, text, c = d.stop()
    frames, _ = can_timeline.decode_log(d.log, DBC)
    common_frame_checks(frames, "loss_from_start")
    degraded = [f for f in frames if f["state"] == "DegradedInput"]
    check(bool(degraded), "loss_from_start: DegradedInput with 10 % loss from the start")
    if degraded:
        dt = degraded[0]["t"] - t_replay
        check(dt <= 1.0, f"loss_from_start: DegradedInput {dt * 1000:.0f} ms after the first packet")
        check(all(f["state"] == "Init" for f in frames if f["t"] < degraded[0]["t"]) and
              not any(f["state"] == "Valid" for f in frames),
              "loss_from_start: Init, then DegradedInput, never Valid")
    check(not any(f["valid"] for f in frames), "loss_from_start: WeatherValid 0 throughout")


def rss_kib(pid):
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return -1


def case_wake_modes(lidarwxd, lidarwx, work):
    """Default: the socket drained once per step (no wake-up per datagram); --wake-on-packet:
    a wake-up per datagram. Both receive, decode and classify the same stream alike."""
    clear = simulate(lidarwx, work, "clear_modes", ["--clear"], 12, 8)
    results = {}
    for label, extra in (("drain", []), ("wake", ["--wake-on-packet"])):
        d = Daemon(lidarwxd, work, "modes_" + label, extra)
        replay(lidarwx, clear, d.port, speed=1.0)
        time.sleep(0.3)
        rc, text, c = d.stop()
        frames, _ = can_timeline.decode_log(d.log, DBC)
        results[label] = c
        check(rc == 0, f"{label}: exit 0")
        check(c.get("udp.received") == c.get("decode.data_packets") and c.get("udp.received", 0) > 1000,
              f"{label}: every packet received and decoded ({c.get('udp.received')}, "
              f"{c.get('decode.data_packets')})")
        check(any(f["valid"] and f["weather"] == "Clear" for f in frames), f"{label}: Valid Clear")
    drain, wake = results["drain"], results["wake"]
    # The stop can end run() in the wake-up of a last period, before its callback.
    timer = drain.get("executive.timer_wakeups", 0)
    check(drain.get("executive.io_wakeups") == 0 and
          timer - 1 <= drain.get("executive.callbacks", -1) <= timer,
          f"drain: one callback per period, none per datagram ({drain.get('executive.io_wakeups')} "
          f"io, {timer} timer, {drain.get('executive.callbacks')} callbacks)")
    check(wake.get("executive.io_wakeups", 0) >= wake.get("udp.received", 0) // 2,
          f"wake: a wake-up per datagram or so ({wake.get('executive.io_wakeups')} for "
          f"{wake.get('udp.received')})")
    check(drain.get("task.frames_classified") == wake.get("task.frames_classified"),
          f"both modes classify the same frames ({drain.get('task.frames_classified')}, "
          f"{wake.get('task.frames_classified')})")


def case_flood(lidarwxd, lidarwx, work):
    d = Daemon(lidarwxd, work, "flood")
    rng = random.Random(11)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    # Warm-up: a few hundred so every buffer the daemon ever touches is touched.
    sizes = [0, 1, 5, 512, 1205, 1206, 1207, 1500, 2048, 2049, 4000, 9000]

    def send(n):
        sent = 0
        for i in range(n):
            size = rng.choice(sizes) if i % 3 else rng.randrange(0, 3000)
            sock.sendto(rng.randbytes(size), ("127.0.0.1", d.port))
            sent += 1
            if i % 200 == 199:
                time.sleep(0.004)  # ~40k/s: stays below the socket buffer
        return sent

    send(500)
    time.sleep(0.3)
    rss0 = rss_kib(d.proc.pid)
    t0 = time.time()
    n = send(20000)
    flood_s = time.time() - t0
    time.sleep(0.5)
    rss1 = rss_kib(d.proc.pid)
    alive = d.proc.poll() is None
    rc, text, c = d.stop()
    total = n + 500
    check(alive and rc == 0, f"flood: daemon alive after {n} datagrams in {flood_s:.2f} s, exit 0")
    # Under AddressSanitizer (preset asan) freed memory waits in its quarantine, so RSS grows
    # by design; the plain build checks the daemon's own memory.
    if os.environ.get("LIDARWX_SANITIZED") != "1":
        check(rss1 - rss0 <= 256, f"flood: RSS {rss0} -> {rss1} KiB (growth <= 256 KiB)")
    seen = c.get("udp.received", 0) + c.get("udp.dropped_oversize", 0) + c.get("udp.dropped_short", 0)
    check(seen >= 0.99 * total, f"flood: datagrams accounted for in the exit counters ({seen} of {total})")
    check(c.get("udp.dropped_oversize", 0) > 0 and c.get("udp.dropped_short", 0) > 0,
          f"flood: oversize ({c.get('udp.dropped_oversize')}) and empty ({c.get('udp.dropped_short')}) counted")
    check(c.get("decode.wrong_size", 0) > 0 and c.get("decode.datagrams") == c.get("udp.received"),
          f"flood: wrong sizes counted by the decoder ({c.get('decode.wrong_size')})")
    check(c.get("decode.data_packets", 0) + c.get("decode.wrong_size", 0) +
          c.get("decode.position_packets", 0) <= c.get("decode.datagrams", 0),
          "flood: decode counters consistent")
    frames, _ = can_timeline.decode_log(d.log, DBC)
    check(len(frames) > 5 and all(f["crc_ok"] for f in frames) and not any(f["valid"] for f in frames),
          "flood: status frames keep coming, never valid weather from garbage")


def case_config(lidarwxd, lidarwx, work):
    def run(args, toml=None):
        if toml is not None:
            path = os.path.join(work, "config.toml")
            open(path, "w").write(toml)
            args = ["--config", path, *args]
        r = subprocess.run([lidarwxd, *args], capture_output=True, text=True, timeout=10)
        return r.returncode, r.stderr.strip().splitlines()

    cases = [
        ("[can]\nstatus_id = 0x800\n", [], "config.toml: can.status_id: must be 0..0x7FF"),
        ("[can]\nstatus_idd = 1\n", [], "config.toml: can.status_idd: unknown key"),
        ("[tracker]\ntimeout_ms = \"500\"\n", [], "config.toml: tracker.timeout_ms: must be an integer"),
        ("[input]\nudp = \"localhost:2368\"\n", [], "config.toml: input.udp: must be ADDR:PORT"),
        ("[input]\nreorder_depth = 3\n", [], "config.toml: input.reorder_depth: must be 0..2"),
        ("[tracker]\nevidence_max_loss_permille = 1000\n", [],
         "config.toml: tracker.evidence_max_loss_permille: must be 0..999"),
        # Found by fuzz_daemon_config: Debian's toml++ reaches undefined behaviour on it.
        (" [\u01fb:", [], "config.toml: character toml++ 3.3.0 cannot read safely (line 1)"),
        ("[can]\ncandump_log = \"-\"\n", ["--cycle-ms", "5"], "command line: can.cycle_ms: must be 10..10000"),
        (None, ["--udp", "127.0.0.1:0"], "can.interface: give --can IFACE and/or --candump-log FILE"),
        (None, ["--return-mode", "last", "--candump-log", "-"], "input.return_mode: must be dual or strongest"),
    ]
    for toml, args, want in cases:
        rc, lines = run(args, toml)
        check(rc == 2 and len(lines) == 1 and lines[0].startswith("lidarwxd: ") and want in lines[0],
              f"config: {want!r} -> one line, exit 2 (got {rc}, {lines})")
    # The example configuration parses: the run gets as far as opening can0 (exit 1, no
    # configuration error), or runs if the host has a can0.
    rc, lines = run(["--config", os.path.join(ROOT, "docs", "lidarwxd.example.toml"),
                     "--udp", "127.0.0.1:0", "--max-runtime-s", "0.2"])
    check(rc in (0, 1) and not any("config" in l for l in lines),
          f"config: docs/lidarwxd.example.toml is accepted (rc {rc}, {lines[:1]})")
    # A file value is overridden by the command line.
    rc, lines = run(["--status-id", "0x123", "--candump-log", os.path.join(work, "o.log"),
                     "--udp", "127.0.0.1:0", "--max-runtime-s", "0.35"],
                    "[can]\nstatus_id = 0x5A0\ncycle_ms = 100\n")
    ids = {l.split()[2].split("#")[0] for l in open(os.path.join(work, "o.log"))}
    check(rc == 0 and ids == {"123", "5A1", "5A2"}, f"config: --status-id overrides the file ({ids})")


def case_filter(lidarwxd, lidarwx, work):
    """--sensor-address: datagrams from any other sender are counted, not processed."""
    d = Daemon(lidarwxd, work, "filter", ["--sensor-address", "10.1.2.3"])
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    for _ in range(50):
        sock.sendto(bytes(1206), ("127.0.0.1", d.port))
    time.sleep(0.3)
    rc, text, c = d.stop()
    check(rc == 0 and c.get("udp.filtered_source") == 50 and c.get("udp.received") == 0
          and c.get("decode.datagrams") == 0,
          f"filter: 50 datagrams from 127.0.0.1 filtered ({c.get('udp.filtered_source')}), none decoded")


def case_files(lidarwxd, lidarwx, work):
    """Issue 13, items 4 and 5: a model or configuration path that is a directory, missing,
    unreadable, empty or truncated is one line naming it and the reason, non-zero exit."""
    def run(args):
        r = subprocess.run([lidarwxd, "--udp", "127.0.0.1:0", "--candump-log",
                            os.path.join(work, "files.log"), "--max-runtime-s", "0.3", *args],
                           capture_output=True, text=True, timeout=20)
        return r.returncode, r.stderr.strip().splitlines()

    empty = os.path.join(work, "empty.bin")
    open(empty, "wb").close()
    short = os.path.join(work, "short.lwxm")
    open(short, "wb").write(open(os.path.join(ROOT, "models", "vlp16_dual.lwxm"), "rb").read(100))
    secret = os.path.join(work, "secret.toml")
    open(secret, "w").write("[can]\ncycle_ms = 100\n")
    os.chmod(secret, 0)
    cases = [(["--model", work], 1, [work, "is a directory"]),
             (["--model", os.path.join(work, "none.lwxm")], 1, ["none.lwxm", "No such file"]),
             (["--model", empty], 1, [empty, "empty file"]),
             (["--model", short], 1, [short, "too short"]),
             (["--config", work], 2, [work, "is a directory"]),
             (["--config", os.path.join(work, "none.toml")], 2, ["none.toml", "cannot open"])]
    if os.geteuid() != 0:
        cases.append((["--config", secret], 2, [secret, "Permission denied"]))
    for args, want_rc, words in cases:
        rc, lines = run(args)
        check(rc == want_rc and len(lines) == 1 and all(w in lines[0] for w in words) and
              "line 0" not in lines[0],
              f"files: {' '.join(args[:1])} {os.path.basename(args[1])} -> one line with "
              f"{words[1:]}, exit {want_rc} (got {rc}, {lines[:2]})")


def log_lines(path):
    return len(open(path).read().splitlines()) if os.path.exists(path) else 0


def logged_frames(frames, diag):
    """Frames a log holds: status, the quantities frames attached to them, diagnostics."""
    return len(frames) + len(diag) + sum(1 for f in frames if f["quantities_crc_ok"] is not None)


def decode_if_present(path):
    return can_timeline.decode_log(path, DBC) if os.path.exists(path) else ([], [])


def faults_page(diag):
    """OutputFaults of every diagnostics page 5 (Faults) frame, by its DBC name."""
    return [x["signals"]["OutputFaults"] for x in diag if x["page_name"] == "Faults"]


def case_pipe(lidarwxd, lidarwx, work):
    """Issue 13, item 6: the log on stdout read by `head -c 100`, which exits at once: the
    daemon lives on (SIGPIPE ignored), the log file keeps every frame, counters at SIGINT."""
    log = os.path.join(work, "pipe.candump")
    err_path = os.path.join(work, "pipe.stderr")
    with open(err_path, "w") as err:
        daemon = subprocess.Popen([lidarwxd, "--udp", "127.0.0.1:0", "--candump-log", "-",
                                   "--candump-log", log, "--max-runtime-s", "60"],
                                  stdout=subprocess.PIPE, stderr=err)
        head = subprocess.Popen(["head", "-c", "100"], stdin=daemon.stdout,
                                stdout=subprocess.PIPE)
        daemon.stdout.close()  # head holds the only read end
        got = head.communicate(timeout=10)[0]
        time.sleep(1.5)
        alive = daemon.poll() is None
        lines_mid = log_lines(log)
        time.sleep(0.5)
        daemon.send_signal(signal.SIGINT)
        rc = daemon.wait(timeout=10)
    text = open(err_path).read()
    c = parse_counters(text)
    check(len(got) == 100, f"pipe: head read its 100 bytes ({len(got)})")
    check(alive and rc == 0, f"pipe: the daemon outlives its reader, exit 0 at SIGINT (rc {rc})")
    frames, diag = decode_if_present(log)
    check(log_lines(log) > lines_mid >= 20,
          f"pipe: the log file keeps growing after the reader left ({lines_mid} lines at 1.5 s)")
    check(c.get("candump_log (stdout).failed", 0) > 0 and
          c.get("candump_log (stdout).last_errno") == 32 and
          c.get(f"candump_log {log}.failed") == 0 and
          c.get(f"candump_log {log}.written") == logged_frames(frames, diag),
          f"pipe: exit counters of both logs (stdout failed {c.get('candump_log (stdout).failed')}"
          f" EPIPE, file written {c.get(f'candump_log {log}.written')})")
    fails = [l for l in text.splitlines() if "write failed" in l]
    check(len(fails) == 1 and "(stdout)" in fails[0] and "Broken pipe" in fails[0],
          f"pipe: one stderr line at the first failure ({fails})")
    faults = faults_page(diag)
    check(faults and faults[-1] & 2 and all((f & 1) == 0 for f in faults),
          f"pipe: diagnostics page 5 OutputFaults bit 1 (log) set in the other log {faults}")


def case_full(lidarwxd, lidarwx, work):
    """Issue 13, item 7: a log that fails every write (/dev/full): one stderr line at the
    first failure, OutputFaults bit 1 in every page 5 frame of the second log, counters."""
    d = Daemon(lidarwxd, work, "full", ["--candump-log", "/dev/full"])
    time.sleep(1.6)  # more than two rotations of the six diagnostics pages
    rc, text, c = d.stop()
    fails = [l for l in text.splitlines() if "/dev/full" in l and "failed" in l and
             not l.startswith("lidarwxd: candump_log ")]
    check(len(fails) == 1 and "No space left on device" in fails[0],
          f"full: exactly one stderr line for the failing log ({fails})")
    frames, diag = decode_if_present(d.log)
    faults = faults_page(diag)
    check(len(faults) >= 2 and all(f == 2 for f in faults),
          f"full: every page 5 frame of the good log has OutputFaults = 2 (log) {faults}")
    check(rc == 0 and c.get("candump_log /dev/full.written") == 0 and
          c.get("candump_log /dev/full.failed") == logged_frames(frames, diag) and
          c.get(f"candump_log {d.log}.written") == logged_frames(frames, diag),
          f"full: exit counters: /dev/full failed {c.get('candump_log /dev/full.failed')}, "
          f"the other log written {c.get(f'candump_log {d.log}.written')} (rc {rc})")
    check(all(f["crc_ok"] for f in frames) and len(frames) >= 10,
          f"full: the other log is complete ({len(frames)} status frames, E2E ok)")


def case_sighup(lidarwxd, lidarwx, work):
    """Issue 13, item 6, as documented in docs/daemon.md: SIGHUP reopens the logs (rotation:
    the file moved away is recreated), the daemon goes on; SIGINT prints the counters."""
    d = Daemon(lidarwxd, work, "sighup")
    time.sleep(0.6)
    rotated = d.log + ".1"
    os.rename(d.log, rotated)
    time.sleep(0.3)
    d.proc.send_signal(signal.SIGHUP)
    time.sleep(0.6)
    alive = d.proc.poll() is None
    d.proc.send_signal(signal.SIGINT)
    rc = d.proc.wait(timeout=10)
    d.err.close()
    text = open(d.err_path).read()
    c = parse_counters(text)
    check(alive and rc == 0, f"sighup: the daemon lives on after SIGHUP, exit 0 at SIGINT (rc {rc})")
    check(f"SIGHUP: reopened {d.log}" in text and c.get(f"candump_log {d.log}.reopened") == 1
          and c.get("executive.notified_signals") == 1 and c.get("executive.stop_signal") == 2,
          "sighup: 'reopened' line, counters reopened=1 notified_signals=1 stop_signal=2")
    old, _ = decode_if_present(rotated)
    new, _ = decode_if_present(d.log)
    check(len(old) >= 6 and len(new) >= 3, f"sighup: frames in the rotated ({len(old)}) and "
                                           f"the new log ({len(new)})")
    check(old and new and (old[-1]["counter"] + 1) % 15 == new[0]["counter"] and
          c.get("task.status_frames_sent") == len(old) + len(new),
          "sighup: no status frame lost or doubled across the rotation")


def main():
    lidarwxd, lidarwx = sys.argv[1], sys.argv[2]
    cases = sys.argv[3:] or ["config", "files", "filter", "pipe", "full", "sighup", "weather",
                             "timeout", "loss", "loss_from_start", "wake_modes", "flood"]
    with tempfile.TemporaryDirectory() as work:
        for name in cases:
            print(f"--- {name}", flush=True)
            globals()["case_" + name](lidarwxd, lidarwx, work)
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed")
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
