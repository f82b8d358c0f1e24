#!/usr/bin/python3
"""lidarwxd under injected faults: tests/faults/fault_sender.py (or `lidarwx replay`, or
tcpreplay over a veth pair) sends a simulated clear recording with a seeded fault plan to the
real daemon; it is stopped with SIGINT; the exit counters and the candump log (decoded with
docs/lidarwx.dbc) are checked against the goals of the field-fault issue:

* looped replay keeps Valid across loops, at most one frame lost per loop, by every replayer;
* a sensor timestamp jump back of 2 s or 30 min costs at most one frame;
* stray duplicates and old packets are rejected and counted, the stream goes on;
* a one-slot reorder is counted as reordered, not as missing;
* 10 % loss from the start: DegradedInput within 1 s, never a valid class without evidence;
* a 1 s stall: missing_packets equals the datagrams dropped;
* corrupted packets are counted by kind, never a crash;
* a 10x flood: every datagram accounted for, memory flat, E2E intact;
* a second source is filtered by --sensor-address.

Usage: test_fault_injection.py LIDARWXD LIDARWX DATA_DIR [CASE...]
Cases: see CASES below (default: every loopback case); `tcpreplay` needs root, ip(8) and
tcpreplay, and exits 77 (skipped, with the reason) without them unless
LIDARWX_NETNS_REQUIRE=1, when that is a failure.
"""
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tools", "scripts"))
sys.path.insert(0, HERE)
import can_timeline  # noqa: E402
import fault_sender as fs  # noqa: E402

DBC = os.path.join(ROOT, "docs", "lidarwx.dbc")
FAILURES = []
SKIP = 77
HOUR_US = fs.HOUR_US
# Decoder outcomes: every datagram the pipeline sees lands in exactly one of them.
OUTCOMES = ("data_packets", "position_packets", "wrong_size", "bad_block_flag", "bad_azimuth",
            "unknown_return_mode", "return_mode_mismatch", "non_monotonic_azimuth",
            "dual_pair_mismatch", "bad_timestamp", "timestamp_regressions",
            "awaiting_detection", "unsupported_sensor")
MALFORMED = ("wrong_size", "bad_block_flag", "bad_azimuth", "unknown_return_mode",
             "return_mode_mismatch", "non_monotonic_azimuth", "dual_pair_mismatch",
             "bad_timestamp")


def check(cond, msg):
    print(("ok   " if cond else "FAIL ") + msg, flush=True)
    if not cond:
        FAILURES.append(msg)
    return cond


class Daemon:
    """lidarwxd writing a candump log; `prefix` runs it elsewhere (ip netns exec NS)."""

    def __init__(self, exe, work, name, udp="127.0.0.1:0", extra=(), prefix=()):
        self.log = os.path.join(work, name + ".candump")
        self.err_path = os.path.join(work, name + ".stderr")
        self.err = open(self.err_path, "w")
        self.proc = subprocess.Popen([*prefix, exe, "--udp", udp, "--candump-log", self.log,
                                      "--max-runtime-s", "120", *extra], stderr=self.err)
        deadline = time.time() + 5
        self.port = None
        while time.time() < deadline and self.port is None and self.proc.poll() is None:
            m = re.search(r"listening on [0-9.]+:(\d+)", open(self.err_path).read())
            if m:
                self.port = int(m.group(1))
            time.sleep(0.02)
        if self.port is None:
            self.proc.kill()
            raise RuntimeError("lidarwxd did not start: " + open(self.err_path).read())

    def kernel_drops(self):
        """Datagrams the kernel dropped at the daemon's socket (its netns's /proc/net/udp)."""
        for line in open(f"/proc/{self.proc.pid}/net/udp").read().splitlines()[1:]:
            f = line.split()
            if int(f[1].split(":")[1], 16) == self.port:
                return int(f[-1])
        return None

    def rss_kib(self):
        for line in open(f"/proc/{self.proc.pid}/status"):
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
        return -1

    def stop(self):
        """SIGINT; (exit code, stderr, {group.key: value}, status frames, diagnostics frames)."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
        try:
            rc = self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            rc = self.proc.wait()
        self.err.close()
        text = open(self.err_path).read()
        counters = {}
        for group, body in re.findall(r"^lidarwxd: (udp|decode|task|candump_log|executive): (.*)$",
                                      text, re.M):
            for k, v in re.findall(r"(\w+)=(-?\d+)", body):
                counters[group + "." + k] = int(v)
        frames, diag = can_timeline.decode_log(self.log, DBC) if os.path.exists(self.log) else ([], [])
        return rc, text, counters, frames, diag


class Run:
    """What one case saw: send window (wall clock), exit counters, CAN frames."""

    def __init__(self, label, t_first, t_last, rc, text, c, frames, diag):
        self.label, self.t_first, self.t_last = label, t_first, t_last
        self.rc, self.text, self.c, self.frames, self.diag = rc, text, c, frames, diag

    def get(self, key, default=None):
        return self.c.get(key, default)

    def complete_frames(self):
        if "decode.frames" not in self.c:
            return None
        return self.c["decode.frames"] - self.c["decode.incomplete_frames"]

    def page(self, page, field):
        """The last value of a diagnostics page field (v16a, v16b, v8), or None."""
        values = [d[field] for d in self.diag if d["page"] == page]
        return values[-1] if values else None

    def streaming(self, after=0.0):
        """Status frames sent while the stream flowed (after `after` s from its start)."""
        return [f for f in self.frames if self.t_first + after <= f["t"] <= self.t_last + 0.05]


def run_case(lidarwxd, work, label, plan, extra=(), sources=("127.0.0.1",), settle=0.7):
    """Starts the daemon, sends the plan with fault_sender, waits `settle` s (every
    diagnostics page goes out again after the last packet), stops it with SIGINT."""
    d = Daemon(lidarwxd, work, label, extra=extra)
    t_first, t_last, _ = fs.send(plan, ("127.0.0.1", d.port), sources)
    time.sleep(settle)
    run = Run(label, t_first, t_last, *d.stop())
    check(run.rc == 0, f"{label}: daemon exits 0 on SIGINT (rc {run.rc})")
    return run


def min_status_interval():
    """Half a cycle less what two steps' compute times may differ by on the wire (docs/can.md):
    1 ms, 5 ms under the sanitizers, whose step over a period's datagrams is several ms."""
    return 0.045 if os.environ.get("LIDARWX_SANITIZED") == "1" else 0.049


def integrity(run, cycle=True):
    """What must hold in any log under any fault: E2E CRC of both messages, alive counters
    +1 mod 15 without gaps, status intervals 0.5..1.5 cycles (+ one step), weather signals
    NotAvailable while not valid, valid only in Valid or DegradedInput."""
    label, frames, diag = run.label, run.frames, run.diag
    check(len(frames) > 5 and len(diag) > 5,
          f"{label}: status ({len(frames)}) and diagnostics ({len(diag)}) frames in the log")
    for name, seq in (("status", frames), ("diagnostics", diag)):
        for ok, what in can_timeline.contract_checks(seq, name):
            check(ok, f"{label}: {what}")
    if cycle and len(frames) > 1:
        dts = [q["t"] - p["t"] for p, q in zip(frames, frames[1:])]
        low = min_status_interval()
        check(all(low <= x <= 0.165 for x in dts),
              f"{label}: status intervals {low * 1000:.0f}..165 ms (min {min(dts) * 1000:.0f}, "
              f"max {max(dts) * 1000:.0f})")
    check(all(f["state"] in ("Valid", "DegradedInput") for f in frames if f["valid"]) and
          all(f["valid"] or f["weather"] == "NotAssessable" for f in frames
              if f["state"] == "Valid"),
          f"{label}: WeatherValid 1 in Valid unless NotAssessable, never outside Valid / "
          f"DegradedInput")


def accounting(run, sent, kernel_drops=0):
    """Every datagram sent is received or dropped by the kernel, and lands in exactly one
    decoder outcome."""
    c, label = run.c, run.label
    seen = sum(c.get("udp." + k, 0) for k in ("received", "dropped_oversize", "dropped_short",
                                              "filtered_source"))
    check(seen + kernel_drops == sent,
          f"{label}: datagrams sent {sent} = seen by the daemon {seen} + kernel drops {kernel_drops}")
    check(c.get("decode.datagrams") == c.get("udp.received") == c.get("task.datagrams"),
          f"{label}: every received datagram decoded ({c.get('decode.datagrams')} of "
          f"{c.get('udp.received')})")
    outcomes = sum(c.get("decode." + k, 0) for k in OUTCOMES)
    check(outcomes == c.get("decode.datagrams"),
          f"{label}: decoder outcomes add up to its datagrams ({outcomes} vs {c.get('decode.datagrams')})")


def valid_across(run, label_what, first_valid_within=1.0):
    """Valid reached within `first_valid_within` s of the first packet and held, Clear,
    until the last one."""
    label = run.label
    streaming = run.streaming()
    first = next((f for f in streaming if f["state"] == "Valid"), None)
    when = "never" if first is None else f"{first['t'] - run.t_first:.2f} s"
    if not check(first is not None and first["t"] - run.t_first <= first_valid_within,
                 f"{label}: Valid within {first_valid_within} s of the first packet ({when})"):
        return
    after = [f for f in streaming if f["t"] >= first["t"]]
    others = sorted({(f["state"], round(f["t"] - run.t_first, 2)) for f in after
                     if f["state"] != "Valid"})
    check(not others, f"{label}: Valid {label_what} (other states at s: {others[:6]})")
    check(all(f["weather"] == "Clear" for f in after if f["valid"]),
          f"{label}: class Clear in every valid frame (clear recording)")


def offline_complete(lidarwx, work, name, plan):
    """Complete frames `lidarwx features` finds in the plan's payloads: the baseline."""
    path = os.path.join(work, name + ".bin")
    fs.write_raw(path, plan)
    out = subprocess.run([lidarwx, "features", path, "--format", "csv"], check=True,
                         capture_output=True, text=True).stdout.splitlines()
    col = out[0].split(",").index("complete")
    return sum(1 for line in out[1:] if line.split(",")[col] == "1")


def inferable_drops(kept_mask):
    """Packets dropped between the first and the last packet sent: what timestamp gaps show."""
    first = kept_mask.index(True)
    last = len(kept_mask) - 1 - kept_mask[::-1].index(True)
    return sum(1 for k in kept_mask[first:last + 1] if not k)


# ---- recordings -------------------------------------------------------------------------

class Recordings:
    def __init__(self, lidarwx, work, data):
        self.lidarwx, self.work, self.data = lidarwx, work, data
        self._cache = {}

    def simulated(self, name, weather, frames, seed):
        """A simulated dual-return recording trimmed to whole revolutions."""
        if name not in self._cache:
            out = os.path.join(self.work, name + "_sim.pcap")
            subprocess.run([self.lidarwx, "simulate", "--scene", "empty_road", "--frames",
                            str(frames), *weather, "--return-mode", "dual", "--seed", str(seed),
                            "--out", out], check=True, capture_output=True)
            self._cache[name] = fs.whole_revolutions(fs.load(out))
        return self._cache[name]

    def clear(self):
        return self.simulated("clear", ["--clear"], 25, 21)


# ---- cases ------------------------------------------------------------------------------

def loop_checks(run, lidarwx, work, one_pass, passes):
    """The loop goals: Valid across every seam, at most one frame lost per loop, the seams
    counted as timeline resyncs, nothing counted missing."""
    integrity(run)
    valid_across(run, f"in all {passes} passes")
    baseline = offline_complete(lidarwx, work, run.label + "_continuous",
                                fs.loop(one_pass, passes, continuous_stamps=True))
    got = run.complete_frames()
    check(got is not None and got >= baseline - (passes - 1),
          f"{run.label}: complete frames {got} >= {baseline} (same stream, continuous "
          f"timestamps) - {passes - 1} (one per loop)")
    check(run.page(5, "v16a") == passes - 1,
          f"{run.label}: diagnostics TimelineResyncs = {passes - 1} loop seams ({run.page(5, 'v16a')})")
    check(run.get("decode.missing_packets") == 0 and run.page(0, "v16b") == 0,
          f"{run.label}: no packet counted missing (exit {run.get('decode.missing_packets')}, "
          f"diagnostics {run.page(0, 'v16b')})")


def case_loop_plain(lidarwxd, lidarwx, rec):
    """Plain UDP sender, the recording three times, payloads unchanged."""
    one = rec.clear()
    run = run_case(lidarwxd, rec.work, "loop_plain", fs.loop(one, 3))
    loop_checks(run, lidarwx, rec.work, one, 3)
    accounting(run, 3 * len(one))


def case_loop_replay(lidarwxd, lidarwx, rec):
    """`lidarwx replay REC --loops 3`."""
    one = rec.clear()
    pcap = os.path.join(rec.work, "clear_whole.pcap")
    fs.write_pcap(pcap, one)
    d = Daemon(lidarwxd, rec.work, "loop_replay")
    r = subprocess.run([lidarwx, "replay", pcap, "--to", f"127.0.0.1:{d.port}", "--loops", "3"],
                       capture_output=True, text=True)
    t_last = time.time()
    m = re.search(r"at speed [0-9.]+ in ([0-9.]+) s", r.stderr)
    t_first = t_last - float(m.group(1)) if m else t_last
    time.sleep(0.7)
    run = Run("loop_replay", t_first, t_last, *d.stop())
    check(r.returncode == 0 and m is not None,
          f"loop_replay: lidarwx replay exits 0 (rc {r.returncode}, "
          f"{r.stderr.strip().splitlines()[-1] if r.stderr.strip() else 'no report'})")
    check(run.rc == 0, f"loop_replay: daemon exits 0 on SIGINT (rc {run.rc})")
    loop_checks(run, lidarwx, rec.work, one, 3)
    accounting(run, 3 * len(one))


def jump_case(lidarwxd, lidarwx, rec, label, delta_us):
    """A sensor timestamp jump in the middle of a revolution, mid-stream."""
    one = rec.clear()
    at = len(one) // 2 + 40
    run = run_case(lidarwxd, rec.work, label, fs.jump_stamps(one, at, delta_us))
    integrity(run)
    return run, one


def case_jump_back_2s(lidarwxd, lidarwx, rec):
    run, one = jump_case(lidarwxd, lidarwx, rec, "jump_back_2s", -2 * 1000000)
    jump_back_checks(run, lidarwx, rec, one)


def case_jump_back_30min(lidarwxd, lidarwx, rec):
    run, one = jump_case(lidarwxd, lidarwx, rec, "jump_back_30min", -30 * 60 * 1000000)
    jump_back_checks(run, lidarwx, rec, one)


def jump_back_checks(run, lidarwx, rec, one):
    valid_across(run, "across the jump")
    baseline = offline_complete(lidarwx, rec.work, run.label + "_base", one)
    got = run.complete_frames()
    check(got is not None and got >= baseline - 1,
          f"{run.label}: complete frames {got} >= {baseline} (without the jump) - 1")
    check(run.page(5, "v16a") == 1,
          f"{run.label}: diagnostics TimelineResyncs = 1 ({run.page(5, 'v16a')})")
    check(run.get("decode.missing_packets") == 0,
          f"{run.label}: no packet counted missing ({run.get('decode.missing_packets')})")
    accounting(run, len(one))


def case_jump_forward(lidarwxd, lidarwx, rec):
    """Forward by 10 min: whether loss or a resync, the weather stays valid and the state
    is Valid again within one quality window (8 frames) and a cycle."""
    run, one = jump_case(lidarwxd, lidarwx, rec, "jump_forward_10min", 10 * 60 * 1000000)
    at_s = run.t_first + (len(one) // 2 + 40) * fs.period_us(one) / 1e6
    streaming = run.streaming(after=1.0)
    check(all(f["valid"] for f in streaming),
          f"{run.label}: WeatherValid stays 1 across the jump "
          f"({sum(not f['valid'] for f in streaming)} frames not valid)")
    late = [f for f in streaming if f["t"] >= at_s + 0.9]
    check(bool(late) and all(f["state"] == "Valid" for f in late),
          f"{run.label}: Valid again 0.9 s after the jump ({sorted({f['state'] for f in late})})")
    check(run.get("task.frames_classified", 0) >= offline_complete(lidarwx, rec.work, run.label + "_base", one) - 2,
          f"{run.label}: frames keep being classified ({run.get('task.frames_classified')})")
    accounting(run, len(one))


def case_stray(lidarwxd, lidarwx, rec):
    """A duplicate and a packet 1000 slots (0.66 s) old: rejected, counted, nothing lost."""
    one = rec.clear()
    plan = fs.stray_old(fs.duplicate(one, 900), 2200, 1000)
    run = run_case(lidarwxd, rec.work, "stray", plan)
    integrity(run)
    valid_across(run, "with the strays")
    check(run.get("decode.timestamp_regressions") == 2,
          f"stray: timestamp_regressions = 2 ({run.get('decode.timestamp_regressions')})")
    check(run.get("decode.data_packets") == len(one),
          f"stray: every original packet decoded ({run.get('decode.data_packets')} of {len(one)})")
    baseline = offline_complete(lidarwx, rec.work, "stray_base", one)
    check(run.complete_frames() == baseline,
          f"stray: no frame lost ({run.complete_frames()} of {baseline} complete)")
    check(run.get("decode.missing_packets") == 0 and run.page(5, "v16a") == 0
          and run.page(5, "v16b") == 0,
          f"stray: nothing missing ({run.get('decode.missing_packets')}), no resync "
          f"({run.page(5, 'v16a')}), nothing reordered ({run.page(5, 'v16b')})")
    accounting(run, len(plan))


def case_reorder(lidarwxd, lidarwx, rec):
    """Three packets, in three revolutions, each sent one slot late."""
    one = rec.clear()
    plan = one
    for i in (700, 1900, 3100):
        plan = fs.reorder(plan, i, 1)
    run = run_case(lidarwxd, rec.work, "reorder", plan)
    integrity(run)
    valid_across(run, "with the reordered packets")
    check(run.page(5, "v16b") == 3,
          f"reorder: diagnostics ReorderedPackets = 3 ({run.page(5, 'v16b')})")
    check(run.get("decode.missing_packets") == 0 and run.page(0, "v16b") == 0,
          f"reorder: not counted missing (exit {run.get('decode.missing_packets')}, "
          f"diagnostics {run.page(0, 'v16b')})")
    check(run.get("decode.timestamp_regressions") == 0 and run.get("decode.data_packets") == len(one),
          f"reorder: none rejected (regressions {run.get('decode.timestamp_regressions')}, "
          f"decoded {run.get('decode.data_packets')} of {len(one)})")
    baseline = offline_complete(lidarwx, rec.work, "reorder_base", one)
    check(run.complete_frames() is not None and run.complete_frames() >= baseline - 3,
          f"reorder: at most one frame per reorder lost ({run.complete_frames()} of {baseline})")
    accounting(run, len(plan))


def case_loss_start(lidarwxd, lidarwx, rec):
    """10 % random loss from the first packet on: no revolution arrives whole. The last 50
    packets are spared, so that every loss lies inside a window a reorder buffer has closed."""
    one = rec.clear()
    plan, dropped = fs.drop_random(one, 0.10, seed=13, last=len(one) - 50)
    kept = set(id(d) for d in plan)
    mask = [id(d) in kept for d in one]
    longest, run_len = 0, 0
    for k in mask:
        run_len = run_len + 1 if k else 0
        longest = max(longest, run_len)
    per_rev = len(one) / 24
    check(0.08 < dropped / len(one) < 0.12 and longest < per_rev,
          f"loss_start: {dropped} of {len(one)} dropped, longest unbroken run {longest} packets "
          f"< one revolution ({per_rev:.0f}): no complete frame can be assembled")
    run = run_case(lidarwxd, rec.work, "loss_start", plan)
    integrity(run)
    streaming = run.streaming()
    first = next((f for f in streaming if f["state"] == "DegradedInput"), None)
    when = "never" if first is None else f"{first['t'] - run.t_first:.2f} s"
    check(first is not None and first["t"] - run.t_first <= 1.0,
          f"loss_start: DegradedInput within 1 s of the first packet ({when}; states "
          f"{sorted({f['state'] for f in streaming})})")
    if first is not None:
        after = [f for f in streaming if f["t"] >= first["t"]]
        check(all(f["state"] == "DegradedInput" for f in after),
              f"loss_start: DegradedInput to the end ({sorted({f['state'] for f in after})})")
    check(not any(f["valid"] for f in run.frames),
          f"loss_start: WeatherValid never 1 without a complete frame "
          f"({sum(f['valid'] for f in run.frames)} valid frames, first class "
          f"{next((f['weather'] for f in run.frames if f['valid']), '-')})")
    want = inferable_drops(mask)
    check(run.get("decode.missing_packets") == want and run.page(0, "v16b") == want,
          f"loss_start: missing_packets = {want} dropped between the first and last packet "
          f"(exit {run.get('decode.missing_packets')}, diagnostics {run.page(0, 'v16b')})")
    accounting(run, len(plan))


def case_fog_start(lidarwxd, lidarwx, rec):
    """Fog from the first packet: the first valid class must be the evidence's, not the
    initial Clear."""
    fog = rec.simulated("fog", ["--fog", "30"], 15, 22)
    run = run_case(lidarwxd, rec.work, "fog_start", fog)
    integrity(run)
    valid = [f for f in run.frames if f["valid"]]
    check(bool(valid) and valid[0]["weather"] == "Fog",
          f"fog_start: the first valid frame says Fog ({valid[0]['weather'] if valid else 'none valid'})")
    check(not any(f["weather"] == "Clear" for f in valid),
          f"fog_start: never a valid Clear in fog ({sum(f['weather'] == 'Clear' for f in valid)} frames)")
    check(valid and valid[-1]["weather"] == "Fog", "fog_start: Fog at the end")
    accounting(run, len(fog))


def case_stall(lidarwxd, lidarwx, rec):
    """The link stalls for 1 s mid-stream (the sensor goes on): SensorTimeout, recovery,
    and exactly the datagrams dropped counted missing."""
    one = rec.clear()
    n = round(1e6 / fs.period_us(one))
    start = 800
    plan = fs.drop_burst(one, start, n)
    run = run_case(lidarwxd, rec.work, "stall", plan)
    integrity(run)
    check(run.get("decode.missing_packets") == n and run.page(0, "v16b") == n,
          f"stall: missing_packets = {n} datagrams dropped (exit {run.get('decode.missing_packets')},"
          f" diagnostics {run.page(0, 'v16b')})")
    t_gap = run.t_first + start * fs.period_us(one) / 1e6
    during = [f for f in run.frames if t_gap + 0.7 <= f["t"] <= t_gap + 1.0]
    check(bool(during) and all(f["state"] == "SensorTimeout" for f in during),
          f"stall: SensorTimeout during the stall ({sorted({f['state'] for f in during})})")
    late = [f for f in run.streaming() if f["t"] >= t_gap + 1.0 + 0.8]
    check(bool(late) and all(f["state"] == "Valid" for f in late),
          f"stall: Valid again 0.8 s after the stall ({sorted({f['state'] for f in late})})")
    accounting(run, len(plan))


def case_corrupt(lidarwxd, lidarwx, rec):
    """Three packets of each kind corrupted, one per revolution: refused packets counted by
    kind and as missing, noise decoded (no checksum can see it), never a crash."""
    one = rec.clear()
    kinds = ["flag", "azimuth", "mode", "truncate", "noise"]
    plan = one
    for k in range(15):
        plan = fs.corrupt(plan, 300 + 160 * k, kinds[k % 5], seed=5)
    run = run_case(lidarwxd, rec.work, "corrupt", plan)
    integrity(run)
    c = run.c
    for kind, key in (("flag", "bad_block_flag"), ("azimuth", "bad_azimuth"),
                      ("mode", "unknown_return_mode"), ("truncate", "wrong_size")):
        check(c.get("decode." + key) == 3, f"corrupt: {kind} x3 counted as {key} ({c.get('decode.' + key)})")
    check(run.page(0, "v8") == 12, f"corrupt: diagnostics MalformedDatagrams = 12 ({run.page(0, 'v8')})")
    check(c.get("decode.missing_packets") == 12 and c.get("decode.data_packets") == len(one) - 12,
          f"corrupt: the 12 refused are missing ({c.get('decode.missing_packets')}), the rest "
          f"decoded ({c.get('decode.data_packets')} of {len(one) - 12})")
    check(all(f["weather"] == "Clear" for f in run.frames if f["valid"]),
          "corrupt: class Clear whenever valid")
    accounting(run, len(plan))


def case_corrupt_bytes(lidarwxd, lidarwx, rec):
    """A real recording (einride, strongest), looped with continuous timestamps, 1 packet in
    5 with 1..8 random bytes overwritten anywhere: whatever the bytes, the daemon lives and
    every datagram is accounted for."""
    one = fs.load(os.path.join(rec.data, "einride_strongest_400pkts.bin"))
    plan = fs.loop(one, 3, continuous_stamps=True)
    # Every fifth packet; from the end, as indexes count the packets not yet corrupted.
    for i in reversed(range(0, len(plan), 5)):
        plan = fs.corrupt(plan, i, "bytes", seed=9)
    run = run_case(lidarwxd, rec.work, "corrupt_bytes", plan, extra=["--return-mode", "strongest"])
    integrity(run)
    check(run.get("decode.datagrams") == len(plan),
          f"corrupt_bytes: all {len(plan)} datagrams reached the decoder ({run.get('decode.datagrams')})")
    accounting(run, len(plan))


def case_flood(lidarwxd, lidarwx, rec):
    """30 000 clean packets (20 s of sensor time) at 10x the dual rate (~15 000/s)."""
    one = rec.clear()
    passes = -(-30000 // len(one))
    plan = fs.speed(fs.loop(one, passes, continuous_stamps=True)[:30000], 10.0)
    d = Daemon(lidarwxd, rec.work, "flood")
    # Warm-up: one pass at the normal rate, so every buffer is touched before the measurement.
    warm = one[:1500]
    fs.send(warm, ("127.0.0.1", d.port))
    time.sleep(0.3)
    rss0 = d.rss_kib()
    shift = fs.stamp(plan[0].payload) - fs.stamp(warm[-1].payload)
    # The flood continues the warm-up's sensor time: one packet period after it.
    plan = [x.copy(payload=fs.with_stamp(x.payload, fs.stamp(x.payload) - shift + 664))
            for x in plan]
    t_first, t_last, _ = fs.send(plan, ("127.0.0.1", d.port))
    time.sleep(0.7)
    seen = {"drops": d.kernel_drops(), "rss1": d.rss_kib(), "alive": d.proc.poll() is None}
    run = Run("flood", t_first, t_last, *d.stop())
    rate = len(plan) / max(1e-6, t_last - t_first)
    check(seen["alive"] and run.rc == 0,
          f"flood: daemon alive after {len(plan)} datagrams in {t_last - t_first:.2f} s "
          f"({rate:.0f}/s), exit 0")
    check(rate >= 5 * 1508, f"flood: sent at >= 5x the dual rate ({rate:.0f}/s; wanted 10x)")
    # Under AddressSanitizer (preset asan) freed memory waits in its quarantine, so RSS grows
    # by design; the plain build checks the daemon's own memory.
    if os.environ.get("LIDARWX_SANITIZED") != "1":
        check(seen["rss1"] - rss0 <= 256,
              f"flood: RSS {rss0} -> {seen['rss1']} KiB (flat: <= 256 KiB)")
    integrity(run, cycle=False)
    valid_across(run, "through the flood")
    drops = seen["drops"] or 0
    accounting(run, len(plan) + len(warm), drops)
    check(run.get("decode.missing_packets") == drops and run.page(0, "v16b") == drops,
          f"flood: missing_packets = kernel drops {drops} (exit {run.get('decode.missing_packets')},"
          f" diagnostics {run.page(0, 'v16b')})")
    check(run.get("decode.timestamp_regressions") == 0 and
          run.get("decode.data_packets") == len(plan) + len(warm) - drops,
          f"flood: every packet that arrived decoded ({run.get('decode.data_packets')})")


def case_second_source(lidarwxd, lidarwx, rec):
    """Another sensor (einride, strongest, looped) on 127.0.0.2 into the same port, the
    daemon bound to --sensor-address 127.0.0.1: filtered, counted, no effect on the weather."""
    one = rec.clear()
    other = fs.load(os.path.join(rec.data, "einride_strongest_400pkts.bin"))
    span = one[-1].t_us
    other = fs.loop(other, int(span // (other[-1].t_us + 1)) + 1, continuous_stamps=True)
    other = [x for x in other if x.t_us <= span]
    plan = fs.merge(one, other, 1)
    run = run_case(lidarwxd, rec.work, "second_source", plan,
                   extra=["--sensor-address", "127.0.0.1"], sources=("127.0.0.1", "127.0.0.2"))
    integrity(run)
    valid_across(run, "with a second source")
    c = run.c
    check(c.get("udp.filtered_source") == len(other) and c.get("udp.received") == len(one),
          f"second_source: {len(other)} filtered ({c.get('udp.filtered_source')}), "
          f"{len(one)} received ({c.get('udp.received')})")
    check(c.get("decode.timestamp_regressions") == 0 and c.get("decode.missing_packets") == 0
          and c.get("task.model_mismatch_frames") == 0,
          "second_source: no regression, loss or mode mismatch from the other stream")
    baseline = offline_complete(lidarwx, rec.work, "second_base", one)
    check(run.complete_frames() == baseline,
          f"second_source: every frame complete ({run.complete_frames()} of {baseline})")
    accounting(run, len(plan))


# ---- tcpreplay over a veth pair ---------------------------------------------------------

class VethPair:
    """Two network namespaces of our own joined by a veth pair, 10.200.13.1 (daemon side)
    and 10.200.13.2 (replay side); nothing reaches any other host. Deleted on close."""
    RX_IP, TX_IP = "10.200.13.1", "10.200.13.2"

    def __init__(self):
        self.remove_stale()
        pid = os.getpid()
        self.rx_ns, self.tx_ns = f"lwxfi_rx_{pid}", f"lwxfi_tx_{pid}"
        self.rx_if, self.tx_if = f"lwxr{pid}", f"lwxt{pid}"
        self.made = []
        try:
            for ns in (self.rx_ns, self.tx_ns):
                self._ip("netns", "add", ns)
                self.made.append(ns)
            self._ip("link", "add", self.rx_if, "netns", self.rx_ns, "type", "veth",
                     "peer", "name", self.tx_if, "netns", self.tx_ns)
            for ns, dev, addr in ((self.rx_ns, self.rx_if, self.RX_IP),
                                  (self.tx_ns, self.tx_if, self.TX_IP)):
                self._ip("-n", ns, "addr", "add", addr + "/24", "dev", dev)
                self._ip("-n", ns, "link", "set", dev, "up")
            self.rx_mac = self._mac(self.rx_ns, self.rx_if)
            self.tx_mac = self._mac(self.tx_ns, self.tx_if)
        except BaseException:
            self.close()
            raise

    @staticmethod
    def remove_stale():
        """Namespaces left by a run that was killed (its process is gone)."""
        r = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True)
        for m in re.finditer(r"^(lwxfi_(?:rx|tx)_(\d+))", r.stdout, re.M):
            if not os.path.exists(f"/proc/{m.group(2)}"):
                subprocess.run(["ip", "netns", "del", m.group(1)], capture_output=True)

    @staticmethod
    def _ip(*args):
        r = subprocess.run(["ip", *args], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"ip {' '.join(args)}: {r.stderr.strip()}")
        return r.stdout

    def _mac(self, ns, dev):
        return re.search(r"link/ether ([0-9a-f:]{17})", self._ip("-n", ns, "link", "show", dev)).group(1)

    def close(self):
        for ns in reversed(self.made):
            subprocess.run(["ip", "netns", "del", ns], capture_output=True)
        self.made = []


def tcpreplay_prerequisites():
    """None when the veth case can run, else why not."""
    if os.geteuid() != 0:
        return "not root (network namespaces need CAP_NET_ADMIN)"
    for tool in ("ip", "tcpreplay", "tcprewrite"):
        if shutil.which(tool) is None:
            return (f"{tool} not found (tools/scripts/install-deps.sh installs iproute2 and "
                    "tcpreplay)")
    try:
        VethPair().close()
    except RuntimeError as e:
        return f"no network namespace or veth support here ({e})"
    return None


def case_tcpreplay(lidarwxd, lidarwx, rec):
    """tcpreplay --loop 3 of the pcap, rewritten to the veth addresses with tcprewrite, from
    one namespace into lidarwxd listening in the other."""
    one = rec.clear()
    pcap = os.path.join(rec.work, "clear_whole.pcap")
    fs.write_pcap(pcap, one)
    pair = VethPair()
    d = None
    try:
        veth_pcap = os.path.join(rec.work, "clear_veth.pcap")
        subprocess.run(["tcprewrite", "--infile", pcap, "--outfile", veth_pcap,
                        f"--enet-smac={pair.tx_mac}", f"--enet-dmac={pair.rx_mac}",
                        f"--srcipmap=0.0.0.0/0:{pair.TX_IP}/32",
                        f"--dstipmap=0.0.0.0/0:{pair.RX_IP}/32", "--fixcsum"],
                       check=True, capture_output=True)
        d = Daemon(lidarwxd, rec.work, "tcpreplay", udp=f"{pair.RX_IP}:2368",
                   extra=["--sensor-address", pair.TX_IP],
                   prefix=["ip", "netns", "exec", pair.rx_ns])
        t_first = time.time()
        # At the recording's packet rate: its packets are evenly spaced, and tcpreplay's
        # timestamp-following timers run 1.25x (nano) to 2.4x (gtod) slow on a loaded VM.
        pps = f"{1e6 / fs.period_us(one):.2f}"
        r = subprocess.run(["ip", "netns", "exec", pair.tx_ns, "tcpreplay", "-i", pair.tx_if,
                            "--pps", pps, "--loop", "3", veth_pcap], capture_output=True, text=True)
        t_last = time.time()
        m = re.search(r"Actual: (\d+) packets .* in ([0-9.]+) seconds", r.stdout)
        if m:
            t_first = t_last - float(m.group(2))
        check(r.returncode == 0 and m is not None and int(m.group(1)) == 3 * len(one),
              f"tcpreplay: sent 3 x {len(one)} packets ({m.group(0) if m else r.stdout + r.stderr})")
        time.sleep(0.7)
        run = Run("tcpreplay", t_first, t_last, *d.stop())
        d = None
    finally:
        if d is not None:
            d.stop()
        pair.close()
    check(run.rc == 0, f"tcpreplay: daemon exits 0 on SIGINT (rc {run.rc})")
    loop_checks(run, lidarwx, rec.work, one, 3)
    accounting(run, 3 * len(one))


CASES = ["loop_plain", "loop_replay", "jump_back_2s", "jump_back_30min", "jump_forward",
         "stray", "reorder", "loss_start", "fog_start", "stall", "corrupt", "corrupt_bytes",
         "flood", "second_source"]


def main():
    # A ctest time-out sends SIGTERM: unwind, so that the namespaces are deleted.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    lidarwxd, lidarwx, data = sys.argv[1:4]
    cases = sys.argv[4:] or CASES
    if "tcpreplay" in cases:
        why = tcpreplay_prerequisites()
        if why is not None:
            if os.environ.get("LIDARWX_NETNS_REQUIRE") == "1":
                print(f"FAIL tcpreplay over veth cannot run: {why} (LIDARWX_NETNS_REQUIRE=1)")
                return 1
            print(f"SKIP tcpreplay over veth: {why}")
            cases = [c for c in cases if c != "tcpreplay"]
            if not cases:
                return SKIP
    t0 = time.time()
    with tempfile.TemporaryDirectory() as work:
        rec = Recordings(lidarwx, work, data)
        for name in cases:
            print(f"--- {name}", flush=True)
            t = time.time()
            try:
                globals()["case_" + name](lidarwxd, lidarwx, rec)
            except Exception as e:  # a harness error is a failure of the case, not a stop
                check(False, f"{name}: raised {type(e).__name__}: {e}")
            print(f"    ({time.time() - t:.1f} s)", flush=True)
    print(f"{len(FAILURES)} check(s) failed in {time.time() - t0:.0f} s")
    for f in FAILURES:
        print("  FAIL " + f)
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
