#include "lidarwx/can_messages.hpp"

#include "lidarwx/fixed_point.hpp"

namespace lidarwx {
namespace {

constexpr std::uint8_t kFrameBytes = 8;

// Intel bit numbering over the 8 payload bytes as one little-endian 64-bit word.
std::uint64_t load_word(const std::array<std::uint8_t, 8>& data) {
  std::uint64_t w = 0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    w |= std::uint64_t{data[i]} << (8U * i);
  }
  return w;
}

void store_word(std::uint64_t w, std::array<std::uint8_t, 8>& data) {
  for (std::size_t i = 0; i < data.size(); ++i) {
    data[i] = static_cast<std::uint8_t>(w >> (8U * i));
  }
}

// One 8-byte frame carrying w under identifier id, E2E-protected by sender.
Status protected_frame(std::uint32_t id, const CanOutputConfig& config, std::uint64_t w,
                       E2eProfile1Sender& sender, const E2eProfile1Config& e2e, CanFrame& out) {
  CanFrame frame;
  frame.id = id;
  frame.extended = config.extended_ids;
  frame.dlc = kFrameBytes;
  store_word(w, frame.data);
  if (sender.protect(e2e, frame.data.data()) != Status::ok) {
    return Status::invalid_argument;
  }
  out = frame;
  return Status::ok;
}

void put_bits(std::uint64_t& w, unsigned start, unsigned length, std::uint32_t value) {
  const std::uint64_t mask = ((std::uint64_t{1} << length) - 1U) << start;
  w = (w & ~mask) | ((std::uint64_t{value} << start) & mask);
}

std::uint32_t get_bits(std::uint64_t w, unsigned start, unsigned length) {
  return static_cast<std::uint32_t>((w >> start) & ((std::uint64_t{1} << length) - 1U));
}

// Bit positions, shared by pack and unpack (docs/can.md).
constexpr unsigned kCounterBit = 8;
constexpr unsigned kClassBit = 16;
constexpr unsigned kStateBit = 20;
constexpr unsigned kConfidenceBit = 24;
constexpr unsigned kMorBit = 32;
constexpr unsigned kRainBit = 48;
constexpr unsigned kValidBit = 60;
constexpr unsigned kMorLowBit = 16;
constexpr unsigned kMorHighBit = 28;
constexpr unsigned kRainLowBit = 40;
constexpr unsigned kRainHighBit = 52;
constexpr unsigned kIntervalBits = 12;
constexpr unsigned kPageBit = 16;
constexpr unsigned kFirstValueBit = 24;
constexpr unsigned kSecondValueBit = 40;
constexpr unsigned kThirdValueBit = 56;

bool id_in_range(std::uint32_t id, bool extended) {
  return id <= (extended ? kCanExtendedIdMask : kCanStandardIdMask);
}

bool is_message(const CanFrame& frame, std::uint32_t id, bool extended) {
  return frame.id == id && frame.extended == extended && frame.dlc == kFrameBytes;
}

E2eProfile1Config e2e_config(std::uint16_t data_id, E2eDataIdMode mode) {
  E2eProfile1Config c;
  c.data_id = data_id;
  c.data_id_mode = mode;
  c.data_length_bytes = kFrameBytes;
  c.crc_offset_bits = 0;
  c.counter_offset_bits = kCounterBit;
  c.data_id_nibble_offset_bits = 12;
  return c;
}

/// Q8.8 mm/h -> 0.1 mm/h: round(q8 * 10 / 256); 65535 -> 2560.
std::uint16_t tenths_mm_h(std::uint16_t rain_q8) {
  return static_cast<std::uint16_t>(round_shift(std::int64_t{rain_q8} * 10, 8));
}

std::uint16_t interval_mor(std::int32_t mor_m) {
  return static_cast<std::uint16_t>(clamp<std::int32_t>(mor_m, 0, kCanIntervalMax));
}

std::uint16_t low16(std::uint32_t v) { return static_cast<std::uint16_t>(v & 0xFFFFU); }
std::uint8_t low8(std::uint32_t v) { return static_cast<std::uint8_t>(v & 0xFFU); }

struct PageValues {
  std::uint16_t first = 0;
  std::uint16_t second = 0;
  std::uint8_t third = 0;
};

PageValues page_values(const DiagnosticCounters& c, DiagPage page) {
  switch (page) {
    case DiagPage::input:
      return {low16(c.datagrams), low16(c.missing_packets), low8(c.malformed_datagrams)};
    case DiagPage::frames: {
      const std::uint32_t half_percent = (std::uint32_t{c.loss_permille} + 2U) / 5U;
      return {low16(c.frames), low16(c.incomplete_frames), saturate<std::uint8_t>(half_percent)};
    }
    case DiagPage::classification:
      return {low16(c.frames_classified), saturate<std::uint16_t>(c.roi_points),
              c.saturated_features};
    case DiagPage::timing:
      return {low16(c.deadline_misses), low16(c.can_send_busy), low8(c.can_send_failed)};
    case DiagPage::scheduling:
      return {low16(c.datagram_budget_exhausted), low16(c.frames_superseded), c.model_check};
    case DiagPage::faults:
      return {low16(c.timeline_resyncs), low16(c.reordered_packets), c.output_faults};
    case DiagPage::novelty: {
      // Distance d^2 in whole units, 12 bits saturated; reason in the top nibble.
      const std::int64_t units = round_shift(c.last_novelty_distance_q16, 16);
      const auto distance =
          static_cast<std::uint32_t>(clamp<std::int64_t>(units, 0, kDiagNoveltyDistanceMax));
      const std::uint32_t reason = c.last_novelty_reason & 0x0FU;
      return {low16(c.not_assessable_frames), static_cast<std::uint16_t>(distance | (reason << 12)),
              c.last_novelty_feature};
    }
  }
  return {};
}

}  // namespace

Status validate(const CanOutputConfig& config) {
  if (!id_in_range(config.status_id, config.extended_ids) ||
      !id_in_range(config.diagnostics_id, config.extended_ids) ||
      !id_in_range(config.quantities_id, config.extended_ids) ||
      config.status_id == config.diagnostics_id || config.status_id == config.quantities_id ||
      config.diagnostics_id == config.quantities_id ||
      config.status_data_id == config.diagnostics_data_id ||
      config.status_data_id == config.quantities_data_id ||
      config.diagnostics_data_id == config.quantities_data_id || config.status_cycle_us <= 0 ||
      config.diagnostics_cycle_us <= 0 || validate(status_e2e_config(config)) != Status::ok) {
    return Status::invalid_argument;
  }
  return Status::ok;
}

E2eProfile1Config status_e2e_config(const CanOutputConfig& config) {
  return e2e_config(config.status_data_id, config.data_id_mode);
}

E2eProfile1Config diagnostics_e2e_config(const CanOutputConfig& config) {
  return e2e_config(config.diagnostics_data_id, config.data_id_mode);
}

E2eProfile1Config quantities_e2e_config(const CanOutputConfig& config) {
  return e2e_config(config.quantities_data_id, config.data_id_mode);
}

QuantitySignals quantity_signals(const WeatherStatus& status) {
  QuantitySignals q;
  if (!status.valid) {
    return q;
  }
  if (status.mor_available && status.mor_interval_available) {
    q.mor_low_m = interval_mor(status.mor_low_m);
    q.mor_high_m = interval_mor(status.mor_high_m);
  }
  if (status.rain_rate_available && status.rain_interval_available) {
    q.rain_low_0p1_mm_h = tenths_mm_h(status.rain_low_q8);  // <= 2560 < kCanIntervalMax
    q.rain_high_0p1_mm_h = tenths_mm_h(status.rain_high_q8);
  }
  return q;
}

StatusSignals status_signals(const WeatherStatus& status) {
  StatusSignals s;
  s.system_state = static_cast<std::uint8_t>(status.state);
  s.weather_valid = status.valid;
  if (!status.valid) {
    if (status.not_assessable) {
      s.weather_class = kCanClassNotAssessable;  // the weather is known to be unknowable
    }
    return s;  // every other weather signal "not available"
  }
  s.weather_class = static_cast<std::uint8_t>(status.weather);
  // Q0.16 -> 0.5 % steps: round(p * 200), at most 200.
  s.confidence_half_percent =
      static_cast<std::uint8_t>(round_shift(std::int64_t{status.confidence_q16} * 200, 16));
  if (status.mor_available) {
    s.mor_m = static_cast<std::uint16_t>(clamp<std::int32_t>(status.mor_m, 0, kCanMorMax));
  }
  if (status.rain_rate_available) {
    s.rain_rate_0p1_mm_h = tenths_mm_h(status.rain_rate_q8);  // <= 2560, below the maximum
  }
  return s;
}

void CanMessageEncoder::reset() {
  status_sender_.reset();
  diagnostics_sender_.reset();
  quantities_sender_.reset();
  next_page_ = 0;
}

Status CanMessageEncoder::encode_quantities(const CanOutputConfig& config,
                                            const WeatherStatus& status, CanFrame& out) {
  if (validate(config) != Status::ok) {
    return Status::invalid_argument;
  }
  const QuantitySignals q = quantity_signals(status);
  std::uint64_t w = 0;
  put_bits(w, kMorLowBit, kIntervalBits, q.mor_low_m);
  put_bits(w, kMorHighBit, kIntervalBits, q.mor_high_m);
  put_bits(w, kRainLowBit, kIntervalBits, q.rain_low_0p1_mm_h);
  put_bits(w, kRainHighBit, kIntervalBits, q.rain_high_0p1_mm_h);
  return protected_frame(config.quantities_id, config, w, quantities_sender_,
                         quantities_e2e_config(config), out);
}

Status CanMessageEncoder::encode_status(const CanOutputConfig& config, const WeatherStatus& status,
                                        CanFrame& out) {
  if (validate(config) != Status::ok) {
    return Status::invalid_argument;
  }
  const StatusSignals s = status_signals(status);
  std::uint64_t w = 0;
  put_bits(w, kClassBit, 4, s.weather_class);
  put_bits(w, kStateBit, 4, s.system_state);
  put_bits(w, kConfidenceBit, 8, s.confidence_half_percent);
  put_bits(w, kMorBit, 16, s.mor_m);
  put_bits(w, kRainBit, 12, s.rain_rate_0p1_mm_h);
  put_bits(w, kValidBit, 1, s.weather_valid ? 1U : 0U);
  return protected_frame(config.status_id, config, w, status_sender_, status_e2e_config(config),
                         out);
}

Status CanMessageEncoder::encode_diagnostics(const CanOutputConfig& config,
                                             const DiagnosticCounters& counters, CanFrame& out) {
  const Status result =
      encode_diagnostics_page(config, counters, static_cast<DiagPage>(next_page_), out);
  if (result == Status::ok) {
    next_page_ = static_cast<std::uint8_t>((next_page_ + 1U) % kDiagPageCount);
  }
  return result;
}

Status CanMessageEncoder::encode_diagnostics_page(const CanOutputConfig& config,
                                                  const DiagnosticCounters& counters, DiagPage page,
                                                  CanFrame& out) {
  if (validate(config) != Status::ok || static_cast<std::uint8_t>(page) >= kDiagPageCount) {
    return Status::invalid_argument;
  }
  const PageValues v = page_values(counters, page);
  std::uint64_t w = 0;
  put_bits(w, kPageBit, 8, static_cast<std::uint8_t>(page));
  put_bits(w, kFirstValueBit, 16, v.first);
  put_bits(w, kSecondValueBit, 16, v.second);
  put_bits(w, kThirdValueBit, 8, v.third);
  return protected_frame(config.diagnostics_id, config, w, diagnostics_sender_,
                         diagnostics_e2e_config(config), out);
}

bool unpack_status(const CanFrame& frame, const CanOutputConfig& config, StatusSignals& out) {
  if (!is_message(frame, config.status_id, config.extended_ids)) {
    return false;
  }
  const std::uint64_t w = load_word(frame.data);
  StatusSignals s;
  s.crc = static_cast<std::uint8_t>(get_bits(w, 0, 8));
  s.alive_counter = static_cast<std::uint8_t>(get_bits(w, kCounterBit, 4));
  s.weather_class = static_cast<std::uint8_t>(get_bits(w, kClassBit, 4));
  s.system_state = static_cast<std::uint8_t>(get_bits(w, kStateBit, 4));
  s.confidence_half_percent = static_cast<std::uint8_t>(get_bits(w, kConfidenceBit, 8));
  s.mor_m = static_cast<std::uint16_t>(get_bits(w, kMorBit, 16));
  s.rain_rate_0p1_mm_h = static_cast<std::uint16_t>(get_bits(w, kRainBit, 12));
  s.weather_valid = get_bits(w, kValidBit, 1) != 0U;
  out = s;
  return true;
}

bool unpack_quantities(const CanFrame& frame, const CanOutputConfig& config, QuantitySignals& out) {
  if (!is_message(frame, config.quantities_id, config.extended_ids)) {
    return false;
  }
  const std::uint64_t w = load_word(frame.data);
  QuantitySignals q;
  q.crc = static_cast<std::uint8_t>(get_bits(w, 0, 8));
  q.alive_counter = static_cast<std::uint8_t>(get_bits(w, kCounterBit, 4));
  q.mor_low_m = static_cast<std::uint16_t>(get_bits(w, kMorLowBit, kIntervalBits));
  q.mor_high_m = static_cast<std::uint16_t>(get_bits(w, kMorHighBit, kIntervalBits));
  q.rain_low_0p1_mm_h = static_cast<std::uint16_t>(get_bits(w, kRainLowBit, kIntervalBits));
  q.rain_high_0p1_mm_h = static_cast<std::uint16_t>(get_bits(w, kRainHighBit, kIntervalBits));
  out = q;
  return true;
}

bool unpack_diagnostics(const CanFrame& frame, const CanOutputConfig& config, DiagPage& page,
                        DiagnosticCounters& out) {
  if (!is_message(frame, config.diagnostics_id, config.extended_ids)) {
    return false;
  }
  const std::uint64_t w = load_word(frame.data);
  const std::uint32_t p = get_bits(w, kPageBit, 8);
  if (p >= kDiagPageCount) {
    return false;
  }
  const std::uint32_t first = get_bits(w, kFirstValueBit, 16);
  const std::uint32_t second = get_bits(w, kSecondValueBit, 16);
  const std::uint32_t third = get_bits(w, kThirdValueBit, 8);
  page = static_cast<DiagPage>(p);
  switch (page) {
    case DiagPage::input:
      out.datagrams = first;
      out.missing_packets = second;
      out.malformed_datagrams = third;
      break;
    case DiagPage::frames:
      out.frames = first;
      out.incomplete_frames = second;
      out.loss_permille = static_cast<std::uint16_t>(third * 5U);
      break;
    case DiagPage::classification:
      out.frames_classified = first;
      out.roi_points = second;
      out.saturated_features = static_cast<std::uint8_t>(third);
      break;
    case DiagPage::timing:
      out.deadline_misses = first;
      out.can_send_busy = second;
      out.can_send_failed = third;
      break;
    case DiagPage::scheduling:
      out.datagram_budget_exhausted = first;
      out.frames_superseded = second;
      out.model_check = static_cast<std::uint8_t>(third);
      break;
    case DiagPage::faults:
      out.timeline_resyncs = first;
      out.reordered_packets = second;
      out.output_faults = static_cast<std::uint8_t>(third);
      break;
    case DiagPage::novelty:
      out.not_assessable_frames = first;
      out.last_novelty_distance_q16 = static_cast<std::int32_t>((second & 0x0FFFU) << 16);
      out.last_novelty_reason = static_cast<std::uint8_t>(second >> 12);
      out.last_novelty_feature = static_cast<std::uint8_t>(third);
      break;
  }
  return true;
}

}  // namespace lidarwx
