#include "lidarwx/e2e_profile1.hpp"

#include <array>

namespace lidarwx {
namespace {

// Non-reflected CRC-8 table of polynomial 0x1D, built at compile time (256 bytes of flash).
constexpr std::array<std::uint8_t, 256> make_table() {
  std::array<std::uint8_t, 256> table{};
  for (std::uint32_t i = 0; i < 256U; ++i) {
    std::uint32_t c = i;
    for (int bit = 0; bit < 8; ++bit) {
      c = (c & 0x80U) != 0U ? ((c << 1) ^ kCrc8J1850Polynomial) & 0xFFU : (c << 1) & 0xFFU;
    }
    table[i] = static_cast<std::uint8_t>(c);
  }
  return table;
}

constexpr std::array<std::uint8_t, 256> kTable = make_table();
static_assert(kTable[1] == 0x1DU, "CRC-8 J1850 table");
static_assert(kTable[0x80] == 0x26U, "CRC-8 J1850 table");

// Initial value 0x00, no final XOR: the effective Profile 1 register update.
std::uint8_t crc8_raw(std::uint8_t register_value, const std::uint8_t* data, std::size_t length) {
  std::uint8_t c = register_value;
  for (std::size_t i = 0; i < length; ++i) {
    c = kTable[static_cast<std::uint8_t>(c ^ data[i])];
  }
  return c;
}

std::uint8_t crc8_raw_byte(std::uint8_t register_value, std::uint8_t byte) {
  return kTable[static_cast<std::uint8_t>(register_value ^ byte)];
}

std::uint8_t read_nibble(const std::uint8_t* data, std::uint16_t offset_bits) {
  const std::uint8_t byte = data[offset_bits / 8U];
  return (offset_bits % 8U) == 0U ? static_cast<std::uint8_t>(byte & 0x0FU)
                                  : static_cast<std::uint8_t>(byte >> 4);
}

void write_nibble(std::uint8_t* data, std::uint16_t offset_bits, std::uint8_t value) {
  std::uint8_t& byte = data[offset_bits / 8U];
  if ((offset_bits % 8U) == 0U) {
    byte = static_cast<std::uint8_t>((byte & 0xF0U) | (value & 0x0FU));
  } else {
    byte = static_cast<std::uint8_t>((byte & 0x0FU) | ((value & 0x0FU) << 4));
  }
}

std::uint8_t data_id_nibble(const E2eProfile1Config& config) {
  return static_cast<std::uint8_t>((config.data_id >> 8) & 0x0FU);
}

}  // namespace

std::uint8_t crc8_sae_j1850(const std::uint8_t* data, std::size_t length, std::uint8_t start_value,
                            bool is_first_call) {
  const std::uint8_t initial = is_first_call
                                   ? kCrc8J1850InitialValue
                                   : static_cast<std::uint8_t>(start_value ^ kCrc8J1850FinalXor);
  if (data == nullptr) {
    length = 0;
  }
  return static_cast<std::uint8_t>(crc8_raw(initial, data, length) ^ kCrc8J1850FinalXor);
}

Status validate(const E2eProfile1Config& config) {
  const std::uint32_t length = config.data_length_bytes;
  if (length < 2U || length > kE2eP1MaxDataLength) {
    return Status::invalid_argument;
  }
  if (config.crc_offset_bits % 8U != 0U || config.crc_offset_bits / 8U >= length) {
    return Status::invalid_argument;
  }
  if (config.counter_offset_bits % 4U != 0U || config.counter_offset_bits / 8U >= length ||
      config.counter_offset_bits / 8U == config.crc_offset_bits / 8U) {
    return Status::invalid_argument;
  }
  if (config.max_delta_counter < 1U || config.max_delta_counter >= kE2eP1CounterModulo) {
    return Status::invalid_argument;
  }
  switch (config.data_id_mode) {
    case E2eDataIdMode::both:
    case E2eDataIdMode::alt:
    case E2eDataIdMode::low: return Status::ok;
    case E2eDataIdMode::nibble:
      if (config.data_id_nibble_offset_bits % 4U != 0U ||
          config.data_id_nibble_offset_bits / 8U >= length ||
          config.data_id_nibble_offset_bits / 8U == config.crc_offset_bits / 8U ||
          config.data_id_nibble_offset_bits == config.counter_offset_bits) {
        return Status::invalid_argument;
      }
      return Status::ok;
  }
  return Status::invalid_argument;  // a value outside the enum
}

std::uint8_t e2e_profile1_crc(const E2eProfile1Config& config, const std::uint8_t* data,
                              std::uint8_t counter) {
  const auto low = static_cast<std::uint8_t>(config.data_id & 0xFFU);
  const auto high = static_cast<std::uint8_t>(config.data_id >> 8);
  std::uint8_t c = 0x00U;
  switch (config.data_id_mode) {
    case E2eDataIdMode::both: c = crc8_raw_byte(crc8_raw_byte(c, low), high); break;
    case E2eDataIdMode::alt: c = crc8_raw_byte(c, (counter % 2U) == 0U ? low : high); break;
    case E2eDataIdMode::low: c = crc8_raw_byte(c, low); break;
    case E2eDataIdMode::nibble: c = crc8_raw_byte(crc8_raw_byte(c, low), 0x00U); break;
  }
  const std::size_t crc_byte = config.crc_offset_bits / 8U;
  c = crc8_raw(c, data, crc_byte);
  c = crc8_raw(c, data + crc_byte + 1U, config.data_length_bytes - crc_byte - 1U);
  return c;
}

std::uint8_t e2e_profile1_counter(const E2eProfile1Config& config, const std::uint8_t* data) {
  return read_nibble(data, config.counter_offset_bits);
}

Status E2eProfile1Sender::protect(const E2eProfile1Config& config, std::uint8_t* data) {
  if (data == nullptr || validate(config) != Status::ok) {
    return Status::invalid_argument;
  }
  write_nibble(data, config.counter_offset_bits, counter_);
  if (config.data_id_mode == E2eDataIdMode::nibble) {
    write_nibble(data, config.data_id_nibble_offset_bits, data_id_nibble(config));
  }
  data[config.crc_offset_bits / 8U] = e2e_profile1_crc(config, data, counter_);
  counter_ = static_cast<std::uint8_t>((counter_ + 1U) % kE2eP1CounterModulo);
  return Status::ok;
}

E2eCheckStatus E2eProfile1Receiver::check(const E2eProfile1Config& config, const std::uint8_t* data,
                                          std::size_t length) {
  if (data == nullptr || validate(config) != Status::ok || length != config.data_length_bytes) {
    return E2eCheckStatus::bad_argument;
  }
  const std::uint8_t counter = e2e_profile1_counter(config, data);
  if (counter >= kE2eP1CounterModulo) {
    return E2eCheckStatus::bad_counter;
  }
  if (data[config.crc_offset_bits / 8U] != e2e_profile1_crc(config, data, counter)) {
    return E2eCheckStatus::wrong_crc;
  }
  if (config.data_id_mode == E2eDataIdMode::nibble &&
      read_nibble(data, config.data_id_nibble_offset_bits) != data_id_nibble(config)) {
    return E2eCheckStatus::wrong_data_id;
  }
  if (!have_counter_) {
    have_counter_ = true;
    last_counter_ = counter;
    return E2eCheckStatus::initial;
  }
  const auto delta = static_cast<std::uint8_t>((counter + kE2eP1CounterModulo - last_counter_) %
                                               kE2eP1CounterModulo);
  if (delta == 0U) {
    return E2eCheckStatus::repeated;
  }
  last_counter_ = counter;
  if (delta == 1U) {
    return E2eCheckStatus::ok;
  }
  return delta <= config.max_delta_counter ? E2eCheckStatus::ok_some_lost
                                           : E2eCheckStatus::wrong_sequence;
}

const char* to_string(E2eCheckStatus status) {
  switch (status) {
    case E2eCheckStatus::ok: return "ok";
    case E2eCheckStatus::initial: return "initial";
    case E2eCheckStatus::ok_some_lost: return "ok, frames lost";
    case E2eCheckStatus::wrong_sequence: return "wrong sequence";
    case E2eCheckStatus::repeated: return "repeated";
    case E2eCheckStatus::wrong_crc: return "wrong CRC";
    case E2eCheckStatus::wrong_data_id: return "wrong Data ID nibble";
    case E2eCheckStatus::bad_counter: return "bad counter";
    case E2eCheckStatus::bad_argument: return "bad argument";
  }
  return "unknown";
}

}  // namespace lidarwx
