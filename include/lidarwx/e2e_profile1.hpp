// AUTOSAR E2E Profile 1 on a classic CAN payload, and the CRC-8 it is built on.
//
// Why: the weather status drives a safety-relevant decision in the vehicle, so a receiver
// must detect a corrupted, repeated, lost or misrouted frame. Profile 1 does this with an
// 8-bit CRC over a 16-bit Data ID (never transmitted, known to both ends) plus the payload,
// and a 4-bit alive counter. Facts and test vectors: docs/can.md, section "E2E".
//
// CRC-8 SAE J1850 (AUTOSAR Crc_CalculateCRC8): polynomial 0x1D, no reflection, initial
// value 0xFF, final XOR 0xFF; check("123456789") = 0x4B. Chaining rule: a call that is not
// the first of a sequence starts from start_value ^ 0xFF, so chained calls equal one call
// over the concatenated bytes.
//
// Profile 1: CRC = J1850 polynomial with initial value 0x00 and no final XOR (AUTOSAR starts
// with 0xFF as a non-first call and XORs 0xFF at the end, which cancels out) over
//   1. the Data ID bytes, by mode:
//        both:   low byte, then high byte
//        alt:    low byte when the counter is even, high byte when it is odd
//        low:    low byte only (the high byte is not protected)
//        nibble: low byte, then 0x00; the low nibble of the high byte is transmitted in the
//                payload at data_id_nibble_offset_bits
//   2. every payload byte except the CRC byte, in order.
// The alive counter takes 0..14 and wraps mod 15 (15 is never sent).
//
// No heap, no floating point; O(data length) per call.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lidarwx/status.hpp"

namespace lidarwx {

inline constexpr std::uint8_t kCrc8J1850Polynomial = 0x1DU;
inline constexpr std::uint8_t kCrc8J1850InitialValue = 0xFFU;
inline constexpr std::uint8_t kCrc8J1850FinalXor = 0xFFU;

/// AUTOSAR Crc_CalculateCRC8. With is_first_call true, start_value is ignored and the
/// standard initial value is used; otherwise start_value is the result of the previous call.
/// A null pointer is allowed only with length 0.
std::uint8_t crc8_sae_j1850(const std::uint8_t* data, std::size_t length, std::uint8_t start_value,
                            bool is_first_call);

enum class E2eDataIdMode : std::uint8_t { both = 0, alt = 1, low = 2, nibble = 3 };

/// Values of the 4-bit alive counter: 0..14.
inline constexpr std::uint8_t kE2eP1CounterModulo = 15;
/// Largest payload: a classic CAN frame.
inline constexpr std::uint8_t kE2eP1MaxDataLength = 8;

struct E2eProfile1Config {
  std::uint16_t data_id = 0;
  E2eDataIdMode data_id_mode = E2eDataIdMode::both;
  std::uint8_t data_length_bytes = 8;             ///< 2..8
  std::uint16_t crc_offset_bits = 0;              ///< multiple of 8, inside the payload
  std::uint16_t counter_offset_bits = 8;          ///< multiple of 4, not in the CRC byte
  std::uint16_t data_id_nibble_offset_bits = 12;  ///< nibble mode only; multiple of 4
  /// Receiver: largest accepted counter step (1 = no frame may be lost). 1..14.
  std::uint8_t max_delta_counter = 1;
};

/// invalid_argument when a field is out of its documented range or two fields overlap.
Status validate(const E2eProfile1Config& config);

/// The Profile 1 CRC of a payload (its CRC byte is skipped) for a given counter value.
/// The config must be valid and data must hold data_length_bytes bytes.
std::uint8_t e2e_profile1_crc(const E2eProfile1Config& config, const std::uint8_t* data,
                              std::uint8_t counter);

/// Alive counter nibble of a payload.
std::uint8_t e2e_profile1_counter(const E2eProfile1Config& config, const std::uint8_t* data);

/// Sender side (AUTOSAR E2E_P01Protect): writes the counter (and the Data ID nibble in
/// nibble mode), then the CRC, then advances the counter.
class E2eProfile1Sender {
 public:
  /// invalid_argument (nothing written) for an invalid config or a null pointer.
  Status protect(const E2eProfile1Config& config, std::uint8_t* data);
  /// Counter the next protect() writes.
  std::uint8_t next_counter() const { return counter_; }
  void reset() { counter_ = 0; }

 private:
  std::uint8_t counter_ = 0;
};

enum class E2eCheckStatus : std::uint8_t {
  ok = 0,          ///< CRC good, counter advanced by exactly 1
  initial,         ///< CRC good, first frame since reset: the counter is adopted
  ok_some_lost,    ///< CRC good, counter advanced by 2..max_delta_counter
  wrong_sequence,  ///< CRC good, counter jumped further: frames lost; resynchronised on it
  repeated,        ///< CRC good, same counter as the last accepted frame: stale data
  wrong_crc,       ///< corrupted, or another Data ID: the frame must not be used
  wrong_data_id,   ///< nibble mode: the transmitted Data ID nibble is not ours
  bad_counter,     ///< counter value 15, which Profile 1 never sends
  bad_argument,    ///< invalid config, null pointer or wrong length
};
const char* to_string(E2eCheckStatus status);

/// True for the statuses after which the payload may be used (ok, initial, ok_some_lost).
constexpr bool e2e_data_usable(E2eCheckStatus status) {
  return status == E2eCheckStatus::ok || status == E2eCheckStatus::initial ||
         status == E2eCheckStatus::ok_some_lost;
}

/// Receiver side (in the spirit of AUTOSAR E2E_P01Check, without its SYNC phase: after a
/// wrong_sequence the next frame with counter + 1 is ok again).
class E2eProfile1Receiver {
 public:
  /// Checks one received payload of `length` bytes; updates the last counter only when
  /// the CRC is good and the counter is a new value.
  E2eCheckStatus check(const E2eProfile1Config& config, const std::uint8_t* data,
                       std::size_t length);
  void reset() { have_counter_ = false; }

 private:
  bool have_counter_ = false;
  std::uint8_t last_counter_ = 0;
};

}  // namespace lidarwx
