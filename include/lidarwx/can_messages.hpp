// The three CAN messages of lidarwx: the E2E-protected weather status, the intervals of its
// quantities and a multiplexed diagnostics message. Layout, units and value tables are the consumer
// contract in docs/can.md and docs/lidarwx.dbc; this file is their only implementation.
//
// All are classic 8-byte frames, Intel (little-endian) bit numbering: signal bit b is bit
// (b % 8) of byte (b / 8). Both carry AUTOSAR E2E Profile 1 (e2e_profile1.hpp) in the
// default layout: CRC in byte 0, alive counter in bits 8..11, bits 12..15 reserved (they
// carry the Data ID nibble only in nibble mode), each message with its own Data ID.
//
// Status message (default 0x5A0, every 100 ms):
//   bits  0..7   CRC
//   bits  8..11  AliveCounter              0..14
//   bits 16..19  WeatherClass              0 clear, 1 rain, 2 fog, 3 not assessable (state
//                                          VALID or DEGRADED_INPUT, WeatherValid 0), 15 not
//                                          available
//   bits 20..23  SystemState               SystemState values 0..5
//   bits 24..31  WeatherConfidence         0.5 %/bit, 0..200; 255 not available
//   bits 32..47  VisibilityMor             1 m/bit, 0..65534 (saturated); 65535 not available
//   bits 48..59  RainRate                  0.1 mm/h per bit, 0..4094; 4095 not available
//   bit  60      WeatherValid              1 when the state is VALID or DEGRADED_INPUT
// "Not available" whenever the weather is not valid (and MOR / rain rate also outside fog /
// rain or without their regression head).
//
// Quantities message (default 0x5A2, sent with every status message):
//   bits  0..7   CRC
//   bits  8..11  AliveCounter              0..14
//   bits 16..27  MorLow                    1 m/bit, 0..4094 (saturated); 4095 not available
//   bits 28..39  MorHigh                   as MorLow
//   bits 40..51  RainRateLow               0.1 mm/h per bit, 0..4094; 4095 not available
//   bits 52..63  RainRateHigh              as RainRateLow
// The 10th..90th percentile interval of VisibilityMor and RainRate of the status message
// sent with it; "not available" whenever the point value is, or the model has no intervals.
//
// Diagnostics message (default 0x5A1, one page per 100 ms, pages 0..6 in turn):
//   bits 16..23 DiagPage (multiplexor); per page two 16-bit values at bits 24 and 40 and
//   one 8-bit value at bit 56, the low bits of monotonic counters (they wrap; take
//   differences modulo 2^16 or 2^8), see DiagPage.
//
// No heap, no floating point; O(1) per frame.
#pragma once

#include <cstdint>

#include "lidarwx/can_frame.hpp"
#include "lidarwx/cyclic_io.hpp"
#include "lidarwx/e2e_profile1.hpp"
#include "lidarwx/status.hpp"
#include "lidarwx/weather_status.hpp"

namespace lidarwx {

struct CanOutputConfig {
  std::uint32_t status_id = 0x5A0U;
  std::uint32_t diagnostics_id = 0x5A1U;
  std::uint32_t quantities_id = 0x5A2U;
  bool extended_ids = false;  ///< 29-bit identifiers
  std::uint16_t status_data_id = 0x05A0U;
  std::uint16_t diagnostics_data_id = 0x05A1U;
  std::uint16_t quantities_data_id = 0x05A2U;
  E2eDataIdMode data_id_mode = E2eDataIdMode::both;
  MonotonicUs status_cycle_us = 100000;       ///< > 0
  MonotonicUs diagnostics_cycle_us = 100000;  ///< one page per cycle; > 0
};

/// invalid_argument for an identifier out of range, equal identifiers, equal Data IDs,
/// or a cycle <= 0.
Status validate(const CanOutputConfig& config);

/// The E2E layout of each message (CRC byte 0, counter bits 8..11, 8 bytes).
E2eProfile1Config status_e2e_config(const CanOutputConfig& config);
E2eProfile1Config diagnostics_e2e_config(const CanOutputConfig& config);
E2eProfile1Config quantities_e2e_config(const CanOutputConfig& config);

inline constexpr std::uint8_t kCanClassNotAvailable = 15;
inline constexpr std::uint8_t kCanClassNotAssessable = 3;  ///< frames unlike the training data
inline constexpr std::uint8_t kCanConfidenceNotAvailable = 255;
inline constexpr std::uint16_t kCanMorNotAvailable = 65535;
inline constexpr std::uint16_t kCanMorMax = 65534;
inline constexpr std::uint16_t kCanRainRateNotAvailable = 4095;
inline constexpr std::uint16_t kCanRainRateMax = 4094;

/// Raw signal values of the status message (units in the header comment).
struct StatusSignals {
  std::uint8_t crc = 0;
  std::uint8_t alive_counter = 0;
  std::uint8_t weather_class = kCanClassNotAvailable;
  std::uint8_t system_state = 0;
  std::uint8_t confidence_half_percent = kCanConfidenceNotAvailable;
  std::uint16_t mor_m = kCanMorNotAvailable;
  std::uint16_t rain_rate_0p1_mm_h = kCanRainRateNotAvailable;
  bool weather_valid = false;
};

/// The raw values that represent a status (crc and alive_counter left 0).
StatusSignals status_signals(const WeatherStatus& status);

inline constexpr std::uint16_t kCanIntervalNotAvailable = 4095;
inline constexpr std::uint16_t kCanIntervalMax = 4094;

/// Raw signal values of the quantities message (units in the header comment).
struct QuantitySignals {
  std::uint8_t crc = 0;
  std::uint8_t alive_counter = 0;
  std::uint16_t mor_low_m = kCanIntervalNotAvailable;
  std::uint16_t mor_high_m = kCanIntervalNotAvailable;
  std::uint16_t rain_low_0p1_mm_h = kCanIntervalNotAvailable;
  std::uint16_t rain_high_0p1_mm_h = kCanIntervalNotAvailable;
};

/// The raw values that represent a status's intervals (crc and alive_counter left 0).
QuantitySignals quantity_signals(const WeatherStatus& status);

/// Pages of the diagnostics message: which counters each carries (16, 16, 8 bits).
enum class DiagPage : std::uint8_t {
  input = 0,           ///< datagrams, missing packets, malformed datagrams
  frames = 1,          ///< frames, incomplete frames, window packet loss in 0.5 %
  classification = 2,  ///< frames classified, ROI points of the last frame, saturated z
  timing = 3,          ///< deadline misses, CAN send busy, CAN send failed
  scheduling = 4,      ///< datagram budget exhausted, frames superseded, model check
  faults = 5,          ///< timeline resyncs, reordered packets, output faults (bit mask)
  novelty = 6,         ///< not-assessable frames, last novelty distance (12 bits) and reason
                       ///< (4 bits), feature index of the last classified frame
};
inline constexpr std::uint8_t kDiagPageCount = 7;
/// Page novelty: bits 40..51 the last distance d^2 in whole units, 4095 = 4095 or more;
/// bits 52..55 its NoveltyReason; bits 56..63 the feature index.
inline constexpr std::int32_t kDiagNoveltyDistanceMax = 4095;

/// Bits of DiagnosticCounters::output_faults: an output of the owner that is failing now.
inline constexpr std::uint8_t kOutputFaultCan = 1U << 0;  ///< the CAN driver / socket
inline constexpr std::uint8_t kOutputFaultLog = 1U << 1;  ///< a log or trace sink

/// What the diagnostics message reports (full-width; the frame carries the low bits).
struct DiagnosticCounters {
  std::uint32_t datagrams = 0;
  std::uint32_t missing_packets = 0;
  std::uint32_t malformed_datagrams = 0;  ///< refused by the packet check, any reason
  std::uint32_t frames = 0;
  std::uint32_t incomplete_frames = 0;
  std::uint16_t loss_permille = 0;  ///< sent as loss_permille / 5 (0.5 %), rounded
  std::uint32_t frames_classified = 0;
  std::uint32_t roi_points = 0;         ///< ROI samples of the last frame (saturated 16 bit)
  std::uint8_t saturated_features = 0;  ///< of the last classified frame
  std::uint32_t deadline_misses = 0;
  std::uint32_t can_send_busy = 0;
  std::uint32_t can_send_failed = 0;
  std::uint32_t datagram_budget_exhausted = 0;  ///< steps that stopped at the budget
  std::uint32_t frames_superseded = 0;          ///< pending frames replaced by a newer one unsent
  std::uint8_t model_check = 0;                 ///< ModelCheck value of the loaded model
  std::uint32_t timeline_resyncs = 0;       ///< sensor timestamp jumps that began a fresh timeline
  std::uint32_t reordered_packets = 0;      ///< late packets accepted inside the reorder window
  std::uint8_t output_faults = 0;           ///< kOutputFault* bits, as set by the owner
  std::uint32_t not_assessable_frames = 0;  ///< frames of evidence not assessable
  std::int32_t last_novelty_distance_q16 = 0;  ///< sent as round(d^2), 12 bits saturated
  std::uint8_t last_novelty_reason = 0;        ///< NoveltyReason (4 bits)
  std::uint8_t last_novelty_feature = 0;       ///< feature index (8 bits)
};

/// Packs and protects both messages; owns their alive counters and the page rotation.
class CanMessageEncoder {
 public:
  /// Counters to 0, first diagnostics page 0.
  void reset();
  /// invalid_argument (out untouched) for an invalid config.
  Status encode_status(const CanOutputConfig& config, const WeatherStatus& status, CanFrame& out);
  /// The intervals of the status, with their own alive counter.
  Status encode_quantities(const CanOutputConfig& config, const WeatherStatus& status,
                           CanFrame& out);
  /// The next page in turn.
  Status encode_diagnostics(const CanOutputConfig& config, const DiagnosticCounters& counters,
                            CanFrame& out);
  /// A given page, without advancing the rotation.
  Status encode_diagnostics_page(const CanOutputConfig& config, const DiagnosticCounters& counters,
                                 DiagPage page, CanFrame& out);

 private:
  E2eProfile1Sender status_sender_{};
  E2eProfile1Sender diagnostics_sender_{};
  E2eProfile1Sender quantities_sender_{};
  std::uint8_t next_page_ = 0;
};

/// Raw signals of a status frame. False (out untouched) when the identifier, its format or
/// the length is not the configured status message. Does not check E2E: use
/// E2eProfile1Receiver with status_e2e_config() on frame.data first.
bool unpack_status(const CanFrame& frame, const CanOutputConfig& config, StatusSignals& out);

/// Raw signals of a quantities frame; as unpack_status (no E2E check).
bool unpack_quantities(const CanFrame& frame, const CanOutputConfig& config, QuantitySignals& out);

/// The page of a diagnostics frame and its three values written into the matching fields
/// of out (low bits only; loss_permille as sent x 5). Other fields are left as they were.
bool unpack_diagnostics(const CanFrame& frame, const CanOutputConfig& config, DiagPage& page,
                        DiagnosticCounters& out);

}  // namespace lidarwx
