"""AUTOSAR E2E Profile 1 check of a lidarwx CAN frame from the DBC alone (docs/can.md):
the Data ID, its mode and the CRC signal come from the frame's DBC attributes. Written
independently of the C++ encoder; used by tools/scripts/can_timeline.py and tests/can/test_dbc.py.
"""


def crc8_j1850_p1(data_id_bytes, payload_without_crc):
    """E2E Profile 1 CRC: polynomial 0x1D, start 0x00, no final XOR, bit by bit."""
    crc = 0
    for byte in list(data_id_bytes) + list(payload_without_crc):
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc


def e2e_crc(frame, db, data, counter):
    """The expected CRC of `data` (8 bytes) sent with alive counter `counter`."""
    data_id = int(frame.attribute("E2E_DataID", db))
    mode = frame.attribute("E2E_DataIDMode", db)
    crc_signal = frame.signal_by_name(frame.attribute("E2E_CRCSignal", db))
    lo, hi = data_id & 0xFF, data_id >> 8
    ids = {"BOTH": [lo, hi], "ALT": [lo if counter % 2 == 0 else hi], "LOW": [lo],
           "NIBBLE": [lo, 0]}[mode]
    crc_byte = crc_signal.start_bit // 8
    return crc8_j1850_p1(ids, [b for i, b in enumerate(data) if i != crc_byte])
