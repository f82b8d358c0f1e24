// CRC-8 SAE J1850 and AUTOSAR E2E Profile 1: the published vectors (docs/can.md, "E2E"),
// the chaining rule, and every receiver status.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <random>
#include <vector>

#include "lidarwx/e2e_profile1.hpp"

namespace lidarwx {
namespace {

std::uint8_t crc8(const std::vector<std::uint8_t>& bytes) {
  return crc8_sae_j1850(bytes.data(), bytes.size(), 0x00, true);
}

// Bit-at-a-time reference, independent of the library's table.
std::uint8_t reference_crc8(std::uint8_t initial, const std::vector<std::uint8_t>& bytes) {
  unsigned c = initial;
  for (std::uint8_t b : bytes) {
    c ^= b;
    for (int i = 0; i < 8; ++i) c = (c & 0x80U) ? ((c << 1) ^ 0x1DU) & 0xFFU : (c << 1) & 0xFFU;
  }
  return static_cast<std::uint8_t>(c);
}

TEST(Crc8J1850, AutosarExampleVectors) {
  EXPECT_EQ(crc8({0x00, 0x00, 0x00, 0x00}), 0x59);
  EXPECT_EQ(crc8({0xF2, 0x01, 0x83}), 0x37);
  EXPECT_EQ(crc8({0x0F, 0xAA, 0x00, 0x55}), 0x79);
  EXPECT_EQ(crc8({0x00, 0xFF, 0x55, 0x11}), 0xB8);
  EXPECT_EQ(crc8({0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}), 0xCB);
  EXPECT_EQ(crc8({0x92, 0x6B, 0x55}), 0x8C);
  EXPECT_EQ(crc8({0xFF, 0xFF, 0xFF, 0xFF}), 0x74);
}

TEST(Crc8J1850, CheckValueOfTheDigitString) {
  const char* check = "123456789";
  EXPECT_EQ(crc8_sae_j1850(reinterpret_cast<const std::uint8_t*>(check), 9, 0x00, true), 0x4B);
}

TEST(Crc8J1850, FirstCallIgnoresTheStartValueAndEmptyInputGivesInitXorFinal) {
  const std::vector<std::uint8_t> d = {0xF2, 0x01, 0x83};
  EXPECT_EQ(crc8_sae_j1850(d.data(), d.size(), 0x5A, true), 0x37);
  EXPECT_EQ(crc8_sae_j1850(nullptr, 0, 0x00, true), 0x00);  // 0xFF ^ 0xFF
}

TEST(Crc8J1850, ChainedCallsEqualOneCallOverTheConcatenation) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<std::uint8_t> d(1 + rng() % 40);
    for (auto& b : d) b = static_cast<std::uint8_t>(rng());
    const std::size_t cut = rng() % (d.size() + 1);
    const std::uint8_t first = crc8_sae_j1850(d.data(), cut, 0x00, true);
    const std::uint8_t chained = crc8_sae_j1850(d.data() + cut, d.size() - cut, first, false);
    EXPECT_EQ(chained, crc8(d));
    EXPECT_EQ(crc8(d), reference_crc8(0xFF, d) ^ 0xFF);
  }
}

E2eProfile1Config p1(E2eDataIdMode mode) {
  E2eProfile1Config c;
  c.data_id = 0x0123;
  c.data_id_mode = mode;
  return c;  // CRC in byte 0, counter in the low nibble of byte 1, 8 bytes
}

TEST(E2eProfile1, PublishedVectorsOnAnAllZeroPdu) {
  struct Case {
    E2eDataIdMode mode;
    std::uint8_t counter;
    std::uint8_t crc;
  };
  for (const Case& k : {Case{E2eDataIdMode::both, 0, 0xCC}, Case{E2eDataIdMode::both, 1, 0x91},
                        Case{E2eDataIdMode::low, 0, 0xCE}, Case{E2eDataIdMode::alt, 1, 0x02}}) {
    const E2eProfile1Config config = p1(k.mode);
    E2eProfile1Sender sender;
    std::array<std::uint8_t, 8> pdu{};
    for (std::uint8_t i = 0; i <= k.counter; ++i) {
      pdu.fill(0);
      ASSERT_EQ(sender.protect(config, pdu.data()), Status::ok);
    }
    EXPECT_EQ(pdu[0], k.crc) << "mode " << int(k.mode) << " counter " << int(k.counter);
    EXPECT_EQ(pdu[1], k.counter);
    for (std::size_t i = 2; i < pdu.size(); ++i) EXPECT_EQ(pdu[i], 0);
  }
}

TEST(E2eProfile1, CrcMatchesTheDefinitionForEveryModeAndLayout) {
  // Reference: init 0x00, no final XOR, Data ID bytes by mode, then the data without the CRC.
  std::mt19937 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    E2eProfile1Config c;
    c.data_id = static_cast<std::uint16_t>(rng());
    c.data_id_mode = static_cast<E2eDataIdMode>(rng() % 4);
    c.data_length_bytes = static_cast<std::uint8_t>(3 + rng() % 6);
    c.crc_offset_bits = static_cast<std::uint16_t>(8 * (rng() % c.data_length_bytes));
    do {
      c.counter_offset_bits = static_cast<std::uint16_t>(4 * (rng() % (2 * c.data_length_bytes)));
    } while (c.counter_offset_bits / 8 == c.crc_offset_bits / 8);
    do {
      c.data_id_nibble_offset_bits =
          static_cast<std::uint16_t>(4 * (rng() % (2 * c.data_length_bytes)));
    } while (c.data_id_nibble_offset_bits / 8 == c.crc_offset_bits / 8 ||
             c.data_id_nibble_offset_bits == c.counter_offset_bits);
    ASSERT_EQ(validate(c), Status::ok);
    std::array<std::uint8_t, 8> pdu{};
    for (auto& b : pdu) b = static_cast<std::uint8_t>(rng());
    E2eProfile1Sender sender;
    const std::uint8_t counter = sender.next_counter();
    ASSERT_EQ(sender.protect(c, pdu.data()), Status::ok);

    std::vector<std::uint8_t> stream;
    const auto lo = static_cast<std::uint8_t>(c.data_id & 0xFF);
    const auto hi = static_cast<std::uint8_t>(c.data_id >> 8);
    switch (c.data_id_mode) {
      case E2eDataIdMode::both: stream = {lo, hi}; break;
      case E2eDataIdMode::alt: stream = {counter % 2 == 0 ? lo : hi}; break;
      case E2eDataIdMode::low: stream = {lo}; break;
      case E2eDataIdMode::nibble: stream = {lo, 0x00}; break;
    }
    for (std::size_t i = 0; i < c.data_length_bytes; ++i) {
      if (i != c.crc_offset_bits / 8U) stream.push_back(pdu[i]);
    }
    EXPECT_EQ(pdu[c.crc_offset_bits / 8U], reference_crc8(0x00, stream));
    const std::uint8_t byte = pdu[c.counter_offset_bits / 8U];
    EXPECT_EQ((c.counter_offset_bits % 8 == 0) ? (byte & 0x0F) : (byte >> 4), counter);
    if (c.data_id_mode == E2eDataIdMode::nibble) {
      const std::uint8_t nb = pdu[c.data_id_nibble_offset_bits / 8U];
      EXPECT_EQ((c.data_id_nibble_offset_bits % 8 == 0) ? (nb & 0x0F) : (nb >> 4), hi & 0x0F);
    }
  }
}

TEST(E2eProfile1, CounterRunsZeroToFourteenAndWraps) {
  const E2eProfile1Config config = p1(E2eDataIdMode::both);
  E2eProfile1Sender sender;
  for (int i = 0; i < 40; ++i) {
    std::array<std::uint8_t, 8> pdu{};
    ASSERT_EQ(sender.protect(config, pdu.data()), Status::ok);
    EXPECT_EQ(pdu[1] & 0x0F, i % 15);
  }
}

TEST(E2eProfile1, InvalidLayoutsAreRefused) {
  E2eProfile1Config c = p1(E2eDataIdMode::both);
  EXPECT_EQ(validate(c), Status::ok);
  auto bad = [&](auto mutate) {
    E2eProfile1Config b = c;
    mutate(b);
    return validate(b) == Status::invalid_argument;
  };
  EXPECT_TRUE(bad([](E2eProfile1Config& b) { b.data_length_bytes = 9; }));
  EXPECT_TRUE(bad([](E2eProfile1Config& b) { b.data_length_bytes = 1; }));
  EXPECT_TRUE(bad([](E2eProfile1Config& b) { b.crc_offset_bits = 4; }));
  EXPECT_TRUE(bad([](E2eProfile1Config& b) { b.crc_offset_bits = 64; }));
  EXPECT_TRUE(bad([](E2eProfile1Config& b) { b.counter_offset_bits = 4; }));  // in the CRC byte
  EXPECT_TRUE(bad([](E2eProfile1Config& b) { b.counter_offset_bits = 10; }));
  EXPECT_TRUE(bad([](E2eProfile1Config& b) { b.max_delta_counter = 0; }));
  EXPECT_TRUE(bad([](E2eProfile1Config& b) { b.max_delta_counter = 15; }));
  EXPECT_TRUE(bad([](E2eProfile1Config& b) {
    b.data_id_mode = E2eDataIdMode::nibble;
    b.data_id_nibble_offset_bits = 8;  // on the counter
  }));
  EXPECT_TRUE(bad([](E2eProfile1Config& b) { b.data_id_mode = static_cast<E2eDataIdMode>(4); }));
  E2eProfile1Sender sender;
  std::array<std::uint8_t, 8> pdu{};
  c.data_length_bytes = 0;
  EXPECT_EQ(sender.protect(c, pdu.data()), Status::invalid_argument);
  EXPECT_EQ(sender.next_counter(), 0);
}

TEST(E2eProfile1, ReceiverReportsEveryStatus) {
  E2eProfile1Config config = p1(E2eDataIdMode::both);
  config.max_delta_counter = 3;
  E2eProfile1Sender sender;
  std::vector<std::array<std::uint8_t, 8>> frames(20);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    frames[i].fill(static_cast<std::uint8_t>(0x10 + i));
    ASSERT_EQ(sender.protect(config, frames[i].data()), Status::ok);
  }
  E2eProfile1Receiver rx;
  auto check = [&](const std::array<std::uint8_t, 8>& f) { return rx.check(config, f.data(), 8); };
  EXPECT_EQ(check(frames[0]), E2eCheckStatus::initial);
  EXPECT_EQ(check(frames[1]), E2eCheckStatus::ok);
  EXPECT_EQ(check(frames[1]), E2eCheckStatus::repeated);
  EXPECT_EQ(check(frames[3]), E2eCheckStatus::ok_some_lost);  // one lost
  EXPECT_EQ(check(frames[6]), E2eCheckStatus::ok_some_lost);  // two lost: delta 3
  EXPECT_EQ(check(frames[11]), E2eCheckStatus::wrong_sequence);
  EXPECT_EQ(check(frames[12]), E2eCheckStatus::ok);  // resynchronised
  EXPECT_EQ(check(frames[13]), E2eCheckStatus::ok);
  EXPECT_EQ(check(frames[14]), E2eCheckStatus::ok);
  EXPECT_EQ(check(frames[15]), E2eCheckStatus::ok);  // counter wrapped 14 -> 0
  EXPECT_EQ(frames[15][1] & 0x0F, 0);

  // Every single-bit error is detected (CRC-8 detects all 1-bit errors).
  for (int bit = 0; bit < 64; ++bit) {
    if (bit >= 8 && bit < 12) continue;  // counter bits: checked separately below
    auto f = frames[16];
    f[static_cast<std::size_t>(bit / 8)] ^= static_cast<std::uint8_t>(1U << (bit % 8));
    EXPECT_EQ(check(f), E2eCheckStatus::wrong_crc) << "bit " << bit;
  }
  EXPECT_EQ(check(frames[16]), E2eCheckStatus::ok);

  auto f = frames[17];
  f[1] = static_cast<std::uint8_t>(f[1] | 0x0F);
  EXPECT_EQ(check(f), E2eCheckStatus::bad_counter);

  // Another Data ID: the CRC does not match.
  E2eProfile1Config other = config;
  other.data_id = 0x0124;
  E2eProfile1Receiver rx2;
  EXPECT_EQ(rx2.check(other, frames[17].data(), 8), E2eCheckStatus::wrong_crc);
  EXPECT_EQ(rx2.check(config, frames[17].data(), 7), E2eCheckStatus::bad_argument);
  EXPECT_EQ(rx2.check(config, nullptr, 8), E2eCheckStatus::bad_argument);
  EXPECT_TRUE(e2e_data_usable(E2eCheckStatus::ok_some_lost));
  EXPECT_FALSE(e2e_data_usable(E2eCheckStatus::repeated));
  EXPECT_FALSE(e2e_data_usable(E2eCheckStatus::wrong_sequence));
}

TEST(E2eProfile1, NibbleModeChecksTheTransmittedIdNibble) {
  E2eProfile1Config config = p1(E2eDataIdMode::nibble);
  config.data_id = 0x0A55;
  E2eProfile1Sender sender;
  std::array<std::uint8_t, 8> pdu{};
  ASSERT_EQ(sender.protect(config, pdu.data()), Status::ok);
  EXPECT_EQ(pdu[1], 0xA0);  // Data ID nibble above counter 0
  E2eProfile1Config other = config;
  other.data_id = 0x0B55;  // same low byte, other nibble: CRC identical, nibble differs
  E2eProfile1Receiver rx;
  EXPECT_EQ(rx.check(other, pdu.data(), 8), E2eCheckStatus::wrong_data_id);
  EXPECT_EQ(rx.check(config, pdu.data(), 8), E2eCheckStatus::initial);
}

}  // namespace
}  // namespace lidarwx
