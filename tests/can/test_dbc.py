#!/usr/bin/env python3
"""The DBC is the consumer contract: frames packed by the device library must decode with
docs/lidarwx.dbc (canmatrix) to the physical values their inputs stand for, and the E2E
CRC recomputed from the DBC attributes alone must match.

Usage: test_dbc.py CAN_VECTORS_EXE DBC_FILE
Expected values are derived here from the inputs and docs/can.md, not from the C++ code.
"""
import json
import subprocess
import sys
from decimal import Decimal
from fractions import Fraction

import os

import canmatrix
import canmatrix.formats

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools",
                                "scripts"))
from e2e_dbc import e2e_crc as e2e_expected_crc  # noqa: E402

FAILURES = []


def check(condition, message):
    if not condition:
        FAILURES.append(message)


def round_half_up(x: Fraction) -> int:
    return (x.numerator * 2 + x.denominator) // (2 * x.denominator)


def not_available(frame, decoded, name):
    """VAL_ entries are raw values (DBC). canmatrix 0.9.5 looks named values up with the
    physical value, which misses them on scaled signals: compare raw values instead."""
    signal = frame.signal_by_name(name)
    raw = decoded[name].raw_value
    return signal.values.get(raw) == "NotAvailable"


def near(a, b):
    return abs(Decimal(a) - Decimal(b)) < Decimal("1e-9")


def check_status(frame, db, vector, index):
    data = bytes.fromhex(vector["data"])
    decoded = frame.decode(data)
    phys = {name: s.phys_value for name, s in decoded.items()}
    raw = {name: s.raw_value for name, s in decoded.items()}
    inp = vector["input"]
    where = f"status vector {index} {inp}"
    valid = inp["valid"]
    check(raw["WeatherValid"] == (1 if valid else 0), f"{where}: WeatherValid {raw['WeatherValid']}")
    states = ["Init", "Valid", "DegradedInput", "SensorTimeout", "ModelMismatch", "Fault"]
    check(decoded["SystemState"].named_value == states[inp["state"]],
          f"{where}: SystemState {decoded['SystemState'].named_value}")
    classes = ["Clear", "Rain", "Fog"]
    # docs/can.md: NotAssessable is sent with WeatherValid 0 in states Valid / DegradedInput.
    unknowable = not valid and inp["not_assessable"] and inp["state"] in (1, 2)
    want_class = classes[inp["weather"]] if valid else ("NotAssessable" if unknowable else "NotAvailable")
    check(decoded["WeatherClass"].named_value == want_class,
          f"{where}: WeatherClass {decoded['WeatherClass'].named_value} != {want_class}")
    if valid:
        # Probability to the nearest 0.5 %.
        want = Fraction(round_half_up(Fraction(inp["confidence_q16"], 65536) * 200), 2)
        check(near(phys["WeatherConfidence"], Decimal(want.numerator) / want.denominator),
              f"{where}: WeatherConfidence {phys['WeatherConfidence']} != {float(want)}")
    else:
        check(not_available(frame, decoded, "WeatherConfidence"),
              f"{where}: WeatherConfidence should be NotAvailable")
    if valid and inp["mor_available"]:
        want = min(max(inp["mor_m"], 0), 65534)
        check(near(phys["VisibilityMor"], want), f"{where}: MOR {phys['VisibilityMor']} != {want}")
    else:
        check(not_available(frame, decoded, "VisibilityMor"), f"{where}: MOR available")
    if valid and inp["rain_rate_available"]:
        tenths = round_half_up(Fraction(inp["rain_rate_q8"], 256) * 10)
        check(near(phys["RainRate"], Decimal(tenths) / 10),
              f"{where}: RainRate {phys['RainRate']} != {tenths / 10}")
    else:
        check(not_available(frame, decoded, "RainRate"), f"{where}: rain rate available")
    counter = raw["WxStatus_AliveCounter"]
    check(counter == index % 15, f"{where}: alive counter {counter} != {index % 15}")
    check(raw["WxStatus_CRC"] == e2e_expected_crc(frame, db, data, counter),
          f"{where}: E2E CRC mismatch")


def check_quantities(frame, db, vector, index):
    data = bytes.fromhex(vector["data"])
    decoded = frame.decode(data)
    phys = {name: s.phys_value for name, s in decoded.items()}
    inp = vector["input"]
    where = f"quantities vector {index} {inp}"
    mor = inp["valid"] and inp["mor_available"] and inp["mor_interval_available"]
    rain = inp["valid"] and inp["rain_rate_available"] and inp["rain_interval_available"]
    for signal, field in (("MorLow", "mor_low_m"), ("MorHigh", "mor_high_m")):
        if mor:
            want = min(max(inp[field], 0), 4094)
            check(near(phys[signal], want), f"{where}: {signal} {phys[signal]} != {want}")
        else:
            check(not_available(frame, decoded, signal), f"{where}: {signal} available")
    for signal, field in (("RainRateLow", "rain_low_q8"), ("RainRateHigh", "rain_high_q8")):
        if rain:
            tenths = min(round_half_up(Fraction(inp[field], 256) * 10), 4094)
            check(near(phys[signal], Decimal(tenths) / 10),
                  f"{where}: {signal} {phys[signal]} != {tenths / 10}")
        else:
            check(not_available(frame, decoded, signal), f"{where}: {signal} available")
    counter = decoded["WxQuant_AliveCounter"].raw_value
    check(counter == index % 15, f"{where}: alive counter {counter} != {index % 15}")
    check(decoded["WxQuant_CRC"].raw_value == e2e_expected_crc(frame, db, data, counter),
          f"{where}: E2E CRC mismatch")


DIAG_PAGES = {
    0: [("DatagramsReceived", "datagrams", 16), ("MissingPackets", "missing_packets", 16),
        ("MalformedDatagrams", "malformed_datagrams", 8)],
    1: [("Frames", "frames", 16), ("IncompleteFrames", "incomplete_frames", 16)],
    2: [("FramesClassified", "frames_classified", 16),
        ("SaturatedFeatures", "saturated_features", 8)],
    3: [("DeadlineMisses", "deadline_misses", 16), ("CanSendBusy", "can_send_busy", 16),
        ("CanSendFailed", "can_send_failed", 8)],
    4: [("DatagramBudgetExhausted", "datagram_budget_exhausted", 16),
        ("FramesSuperseded", "frames_superseded", 16), ("ModelCheck", "model_check", 8)],
    5: [("TimelineResyncs", "timeline_resyncs", 16), ("ReorderedPackets", "reordered_packets", 16),
        ("OutputFaults", "output_faults", 8)],
    6: [("NotAssessableFrames", "not_assessable_frames", 16), ("NoveltyReason", "last_novelty_reason", 4),
        ("NoveltyFeature", "last_novelty_feature", 8)],
}


def check_diag(frame, db, vector, index):
    data = bytes.fromhex(vector["data"])
    decoded = frame.decode(data)
    inp = vector["input"]
    page = vector["page"]
    where = f"diag vector {index} page {page}"
    check(decoded["DiagPage"].raw_value == page, f"{where}: DiagPage {decoded['DiagPage'].raw_value}")
    for signal, field, bits in DIAG_PAGES[page]:
        check(signal in decoded, f"{where}: {signal} not decoded")
        if signal in decoded:
            want = inp[field] % (1 << bits)
            check(decoded[signal].raw_value == want,
                  f"{where}: {signal} {decoded[signal].raw_value} != {want}")
    if page == 1:
        want = Fraction(round_half_up(Fraction(inp["loss_permille"], 5)), 2)  # 0.5 % steps
        check(near(decoded["PacketLossWindow"].phys_value, Decimal(want.numerator) / want.denominator),
              f"{where}: PacketLossWindow {decoded['PacketLossWindow'].phys_value}")
    if page == 2:
        check(decoded["RoiPoints"].raw_value == min(inp["roi_points"], 65535), f"{where}: RoiPoints")
    if page == 6:  # d^2 to the nearest whole unit, saturated at 4095
        want = min(round_half_up(Fraction(inp["last_novelty_distance_q16"], 65536)), 4095)
        check(decoded["LastNoveltyDistance"].raw_value == want,
              f"{where}: LastNoveltyDistance {decoded['LastNoveltyDistance'].raw_value} != {want}")
    other_pages = [s for p, sigs in DIAG_PAGES.items() if p != page for s, _, _ in sigs]
    check(not any(s in decoded for s in other_pages), f"{where}: signals of another page decoded")
    counter = decoded["WxDiag_AliveCounter"].raw_value
    check(counter == index % 15, f"{where}: alive counter {counter}")
    check(decoded["WxDiag_CRC"].raw_value == e2e_expected_crc(frame, db, data, counter),
          f"{where}: E2E CRC mismatch")


def main():
    exe, dbc = sys.argv[1], sys.argv[2]
    lines = subprocess.run([exe], check=True, capture_output=True, text=True).stdout.splitlines()
    vectors = [json.loads(line) for line in lines]
    config = vectors[0]
    assert config["kind"] == "config"
    db = canmatrix.formats.loadp_flat(dbc)
    status = db.frame_by_name("LidarWxStatus")
    diag = db.frame_by_name("LidarWxDiag")
    quantities = db.frame_by_name("LidarWxQuantities")

    # The DBC states the library's defaults.
    check(status.arbitration_id.id == config["status_id"], "status CAN ID differs from the default")
    check(diag.arbitration_id.id == config["diag_id"], "diagnostics CAN ID differs from the default")
    check(not status.arbitration_id.extended and not config["extended"], "11-bit identifiers")
    check(status.cycle_time * 1000 == config["status_cycle_us"], "status GenMsgCycleTime")
    check(diag.cycle_time * 1000 == config["diag_cycle_us"], "diagnostics GenMsgCycleTime")
    check(int(status.attribute("E2E_DataID", db)) == config["status_data_id"], "status E2E_DataID")
    check(int(diag.attribute("E2E_DataID", db)) == config["diag_data_id"], "diagnostics E2E_DataID")
    check(quantities.arbitration_id.id == config["quantities_id"], "quantities CAN ID")
    check(quantities.cycle_time * 1000 == config["status_cycle_us"], "quantities GenMsgCycleTime")
    check(int(quantities.attribute("E2E_DataID", db)) == config["quantities_data_id"],
          "quantities E2E_DataID")
    modes = ["BOTH", "ALT", "LOW", "NIBBLE"]
    for f in (status, diag, quantities):
        check(f.attribute("E2E_Profile", db) == "PROFILE_01", f"{f.name}: E2E_Profile")
        check(f.attribute("E2E_DataIDMode", db) == modes[config["data_id_mode"]],
              f"{f.name}: E2E_DataIDMode")
        check(f.size == 8, f"{f.name}: length")
        for s in f.signals:
            check(s.is_little_endian, f"{f.name}.{s.name}: must be Intel (@1)")
            # Tools that check ranges must accept every named raw value (NotAvailable too).
            for raw_value in s.values:
                phys = Decimal(int(raw_value)) * Decimal(str(s.factor)) + Decimal(str(s.offset))
                check(Decimal(str(s.min)) <= phys <= Decimal(str(s.max)),
                      f"{f.name}.{s.name}: named raw value {raw_value} ({phys}) outside "
                      f"[{s.min}, {s.max}]")

    statuses = [v for v in vectors if v["kind"] == "status"]
    diags = [v for v in vectors if v["kind"] == "diag"]
    quants = [v for v in vectors if v["kind"] == "quantities"]
    check(len(quants) == len(statuses), "one quantities frame per status input")
    check(any(v["input"]["mor_interval_available"] and v["input"]["valid"] for v in quants) and
          any(v["input"]["rain_interval_available"] and v["input"]["valid"] for v in quants),
          "vectors with both intervals available")
    for i, v in enumerate(quants):
        check(v["id"] == quantities.arbitration_id.id, f"quantities vector {i}: id")
        check_quantities(quantities, db, v, i)
    check(len(statuses) > 15, "the alive counter must wrap at least once")
    for i, v in enumerate(statuses):
        check(v["id"] == status.arbitration_id.id, f"status vector {i}: id")
        check_status(status, db, v, i)
    for i, v in enumerate(diags):
        check(v["id"] == diag.arbitration_id.id, f"diag vector {i}: id")
        check_diag(diag, db, v, i)

    # A corrupted frame fails the recomputed CRC (the check above can fail).
    data = bytearray(bytes.fromhex(statuses[2]["data"]))
    data[4] ^= 0x01
    counter = status.decode(bytes(data))["WxStatus_AliveCounter"].raw_value
    check(data[0] != e2e_expected_crc(status, db, data, counter), "corruption not detected")

    for f in FAILURES:
        print("FAIL:", f)
    print(f"{len(statuses)} status, {len(quants)} quantities and {len(diags)} diagnostics frames checked, "
          f"{len(FAILURES)} failure(s)")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
