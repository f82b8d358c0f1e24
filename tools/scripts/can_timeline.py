#!/usr/bin/python3
"""Decodes a candump log of lidarwx frames with docs/lidarwx.dbc (canmatrix, python-can)
and prints a readable timeline of the weather status: one line per change of state,
weather or valid flag (or every frame with --all), with the E2E check of each frame. The
intervals of MOR and rain rate (LidarWxQuantities, sent right after each status frame) are
shown next to their point value, e.g. "85 m [51..140]".

Usage: can_timeline.py LOG [--dbc docs/lidarwx.dbc] [--all] [--diag] [--t0 EPOCH_S]
--diag: also every diagnostics frame, its page (Input .. Novelty) and the page's signals.
Exit 0; 1 when no status frame or a bad CRC; 2 when LOG is not a candump -l log.
Importable: decode_log(log, dbc) -> list of status dicts, diagnostics dicts; a status dict
carries the interval of the quantities frame that followed it (mor_low .. rain_high, None
when not available or not received, quantities_crc_ok).
"""
import argparse
import os
import sys

import logging

logging.getLogger("canmatrix").setLevel(logging.ERROR)
import can  # noqa: E402
import canmatrix  # noqa: E402
import canmatrix.formats  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_DBC = os.path.join(HERE, "..", "..", "docs", "lidarwx.dbc")
sys.path.insert(0, HERE)
from e2e_dbc import crc8_j1850_p1, e2e_crc  # noqa: E402,F401


def named(frame, decoded, name):
    """Value-table name of a raw value (canmatrix looks them up with the physical value)."""
    return frame.signal_by_name(name).values.get(decoded[name].raw_value)


def decode_log(log, dbc=DEFAULT_DBC):
    db = canmatrix.formats.loadp_flat(dbc)
    status = db.frame_by_name("LidarWxStatus")
    diag = db.frame_by_name("LidarWxDiag")
    quantities = db.frame_by_name("LidarWxQuantities")
    sid, did = status.arbitration_id.id, diag.arbitration_id.id
    qid = quantities.arbitration_id.id
    out_status, out_diag = [], []
    for m in can.CanutilsLogReader(log):
        data = bytes(m.data)
        if m.arbitration_id == sid and len(data) == 8:
            d = status.decode(data)
            raw = {k: v.raw_value for k, v in d.items()}
            counter = raw["WxStatus_AliveCounter"]
            out_status.append({
                "t": m.timestamp, "data": data, "counter": counter,
                "crc_ok": raw["WxStatus_CRC"] == e2e_crc(status, db, data, counter),
                # A raw value without a name in the DBC (a foreign or corrupted frame) is
                # shown as its number, as the weather class is.
                "state": named(status, d, "SystemState") or str(raw["SystemState"]),
                "weather": named(status, d, "WeatherClass") or str(raw["WeatherClass"]),
                "valid": raw["WeatherValid"] == 1,
                "confidence": None if raw["WeatherConfidence"] == 255
                else raw["WeatherConfidence"] / 2.0,
                "mor": None if raw["VisibilityMor"] == 65535 else raw["VisibilityMor"],
                "rain": None if raw["RainRate"] == 4095 else raw["RainRate"] / 10.0,
                "raw": raw,
                "mor_low": None, "mor_high": None, "rain_low": None, "rain_high": None,
                "quantities_crc_ok": None,
            })
        elif m.arbitration_id == qid and len(data) == 8 and out_status:
            d = quantities.decode(data)
            raw = {k: v.raw_value for k, v in d.items()}
            counter = raw["WxQuant_AliveCounter"]

            def value(name, scale):
                return None if raw[name] == 4095 else raw[name] * scale
            out_status[-1].update({
                "mor_low": value("MorLow", 1), "mor_high": value("MorHigh", 1),
                "rain_low": value("RainRateLow", 0.1), "rain_high": value("RainRateHigh", 0.1),
                "quantities_crc_ok": raw["WxQuant_CRC"] == e2e_crc(quantities, db, data, counter),
            })
        elif m.arbitration_id == did and len(data) == 8:
            d = diag.decode(data)
            raw = {k: v.raw_value for k, v in d.items()}
            counter = raw.get("WxDiag_AliveCounter", (data[1] & 0x0F))
            out_diag.append({"t": m.timestamp, "data": data, "counter": counter,
                             "crc_ok": data[0] == e2e_crc(diag, db, data, counter),
                             "page": data[2],
                             "page_name": named(diag, d, "DiagPage") or str(data[2]),
                             # the page's own signals by their DBC names (page 5: Faults,
                             # TimelineResyncs, ReorderedPackets, OutputFaults)
                             "signals": {k: v for k, v in raw.items() if k not in
                                         ("WxDiag_CRC", "WxDiag_AliveCounter", "DiagPage")},
                             "v16a": data[3] | data[4] << 8, "v16b": data[5] | data[6] << 8,
                             "v8": data[7]})
    return out_status, out_diag


def contract_checks(frames, name="status"):
    """(passed, description) for the invariants every decoded frame sequence keeps
    (docs/can.md): every E2E CRC right, the alive counter +1 mod 15 without gaps, and for
    status frames every weather signal NotAvailable whenever WeatherValid is 0 (the class
    may then say NotAssessable: a frame unlike the training data)."""
    out = [(all(f["crc_ok"] for f in frames), f"every {name} frame's E2E CRC (DBC Data ID)")]
    gaps = [(p["counter"], q["counter"]) for p, q in zip(frames, frames[1:])
            if (p["counter"] + 1) % 15 != q["counter"]]
    out.append((not gaps and all(f["counter"] < 15 for f in frames),
                f"{name} alive counter +1 mod 15 without gaps {gaps[:3]}"))
    if name == "status":
        not_valid = [f for f in frames if not f["valid"]]
        out.append((all(f["weather"] in ("NotAvailable", "NotAssessable") and
                        f["confidence"] is None and f["mor"] is None and f["rain"] is None
                        for f in not_valid),
                     f"weather signals NotAvailable whenever WeatherValid is 0 "
                     f"({len(not_valid)} frames)"))
    return out


def fmt(v, unit, spec="{:.1f}"):
    return "-" if v is None else spec.format(v) + unit


def fmt_interval(v, low, high, unit, spec):
    """The point value with its interval when one came: "85 m [51..140]"."""
    text = fmt(v, unit, spec)
    if v is not None and low is not None and high is not None:
        text += f" [{spec.format(low)}..{spec.format(high)}]"
    return text


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log")
    ap.add_argument("--dbc", default=DEFAULT_DBC)
    ap.add_argument("--all", action="store_true", help="every status frame, not only changes")
    ap.add_argument("--diag", action="store_true",
                    help="print every diagnostics frame: page and signals by their DBC names")
    ap.add_argument("--t0", type=float, default=None, help="time origin (epoch s); default: first frame")
    a = ap.parse_args()
    try:
        frames, diag = decode_log(a.log, a.dbc)
    except ValueError as e:  # python-can's reader on a line that is not candump -l format
        print(f"can_timeline: {a.log}: not a candump log ({e})", file=sys.stderr)
        return 2
    if not frames:
        print("no status frames in", a.log)
        return 1
    t0 = a.t0 if a.t0 is not None else frames[0]["t"]
    print(f"{'time_s':>7}  {'state':<14} {'weather':<13} {'confidence':>10} {'MOR':>18} "
          f"{'rain':>22}  E2E")
    last = None
    bad = sum(1 for f in frames if not f["crc_ok"] or f["quantities_crc_ok"] is False)
    for i, f in enumerate(frames):
        key = (f["state"], f["weather"], f["valid"])
        if a.all or key != last or i == len(frames) - 1:
            print(f"{f['t'] - t0:7.2f}  {f['state']:<14} {f['weather']:<13} "
                  f"{fmt(f['confidence'], ' %'):>10} "
                  f"{fmt_interval(f['mor'], f['mor_low'], f['mor_high'], ' m', '{:.0f}'):>18} "
                  f"{fmt_interval(f['rain'], f['rain_low'], f['rain_high'], ' mm/h', '{:.1f}'):>22}"
                  f"  {'ok' if f['crc_ok'] and f['quantities_crc_ok'] is not False else 'BAD CRC'}")
        last = key
    if a.diag:
        for x in diag:
            values = " ".join(f"{k}={v}" for k, v in x["signals"].items())
            print(f"{x['t'] - t0:7.2f}  diag {x['page_name']:<14} {values}  "
                  f"{'ok' if x['crc_ok'] else 'BAD CRC'}")
    gaps = sum(1 for p, q in zip(frames, frames[1:]) if (p["counter"] + 1) % 15 != q["counter"])
    span = frames[-1]["t"] - frames[0]["t"]
    print(f"{len(frames)} status frames over {span:.1f} s "
          f"(mean cycle {1000 * span / max(1, len(frames) - 1):.1f} ms), {bad} bad CRC, "
          f"{gaps} alive-counter gaps; {len(diag)} diagnostics frames")
    return 0 if bad == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
