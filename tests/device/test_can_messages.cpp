// Status, quantities and diagnostics CAN messages: exact bytes of a hand-computed frame, pack/unpack
// round trips, the alive counter 0..14 with wrap, and the "not available" rules.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <vector>

#include "lidarwx/can_messages.hpp"

namespace lidarwx {
namespace {

// Profile 1 CRC by its definition (bit-wise; init 0, no final XOR; Data ID low, high).
std::uint8_t reference_p1_crc(std::uint16_t data_id, const std::array<std::uint8_t, 8>& d) {
  std::vector<std::uint8_t> bytes = {static_cast<std::uint8_t>(data_id & 0xFF),
                                     static_cast<std::uint8_t>(data_id >> 8)};
  bytes.insert(bytes.end(), d.begin() + 1, d.end());
  unsigned c = 0;
  for (std::uint8_t b : bytes) {
    c ^= b;
    for (int i = 0; i < 8; ++i) c = (c & 0x80U) ? ((c << 1) ^ 0x1DU) & 0xFFU : (c << 1) & 0xFFU;
  }
  return static_cast<std::uint8_t>(c);
}

WeatherStatus fog_status() {
  WeatherStatus s;
  s.state = SystemState::valid;
  s.valid = true;
  s.weather = WeatherClass::fog;
  s.confidence_q16 = 49152;  // 0.75
  s.mor_available = true;
  s.mor_m = 300;
  return s;
}

TEST(CanMessages, StatusFrameBytesAsDocumented) {
  const CanOutputConfig config;
  CanMessageEncoder enc;
  CanFrame f;
  ASSERT_EQ(enc.encode_status(config, fog_status(), f), Status::ok);
  EXPECT_EQ(f.id, 0x5A0U);
  EXPECT_FALSE(f.extended);
  EXPECT_EQ(f.dlc, 8);
  // counter 0 | fog, valid state | 150 = 75 % | MOR 300 m | rain n/a 0xFFF, valid bit 60.
  const std::array<std::uint8_t, 8> expected_tail = {0x00, 0x12, 0x96, 0x2C, 0x01, 0xFF, 0x1F};
  for (std::size_t i = 1; i < 8; ++i) EXPECT_EQ(f.data[i], expected_tail[i - 1]) << "byte " << i;
  EXPECT_EQ(f.data[0], reference_p1_crc(0x05A0, f.data));
}

TEST(CanMessages, StatusRoundTripAndAliveCounterWraps) {
  const CanOutputConfig config;
  CanMessageEncoder enc;
  E2eProfile1Receiver rx;
  for (int i = 0; i < 40; ++i) {
    WeatherStatus s = fog_status();
    s.weather = static_cast<WeatherClass>(i % 3);
    s.state = i % 2 ? SystemState::valid : SystemState::degraded_input;
    s.confidence_q16 = static_cast<std::uint16_t>(i * 1600);
    s.mor_available = s.weather == WeatherClass::fog;
    s.mor_m = i * 2000;  // saturates at 65534 from i = 33
    s.rain_rate_available = s.weather == WeatherClass::rain;
    s.rain_rate_q8 = static_cast<std::uint16_t>(i * 256 + 128);  // i + 0.5 mm/h
    CanFrame f;
    ASSERT_EQ(enc.encode_status(config, s, f), Status::ok);
    const E2eCheckStatus e2e = rx.check(status_e2e_config(config), f.data.data(), f.dlc);
    EXPECT_EQ(e2e, i == 0 ? E2eCheckStatus::initial : E2eCheckStatus::ok) << i;
    StatusSignals u;
    ASSERT_TRUE(unpack_status(f, config, u));
    EXPECT_EQ(u.alive_counter, i % 15);
    EXPECT_EQ(u.crc, f.data[0]);
    EXPECT_EQ(u.weather_class, i % 3);
    EXPECT_EQ(u.system_state, i % 2 ? 1 : 2);
    EXPECT_TRUE(u.weather_valid);
    EXPECT_EQ(u.confidence_half_percent, (i * 1600 * 200 + 32768) / 65536);
    EXPECT_EQ(u.mor_m, s.mor_available ? std::min(i * 2000, 65534) : 65535);
    EXPECT_EQ(u.rain_rate_0p1_mm_h, s.rain_rate_available ? i * 10 + 5 : 4095);
  }
}

TEST(CanMessages, InvalidStatusSendsNotAvailable) {
  WeatherStatus s = fog_status();
  s.state = SystemState::sensor_timeout;
  s.valid = false;
  const StatusSignals sig = status_signals(s);
  EXPECT_EQ(sig.weather_class, kCanClassNotAvailable);
  EXPECT_EQ(sig.confidence_half_percent, kCanConfidenceNotAvailable);
  EXPECT_EQ(sig.mor_m, kCanMorNotAvailable);
  EXPECT_EQ(sig.rain_rate_0p1_mm_h, kCanRainRateNotAvailable);
  EXPECT_EQ(sig.system_state, 3);
  EXPECT_FALSE(sig.weather_valid);
}

// Issue 12: NotAssessable is class 3 with WeatherValid 0 and every quantity not available.
TEST(CanMessages, NotAssessableSendsClassThreeWithWeatherNotValid) {
  WeatherStatus s;
  s.state = SystemState::valid;
  s.valid = false;
  s.not_assessable = true;
  s.weather = WeatherClass::not_assessable;
  CanMessageEncoder enc;
  CanFrame f;
  ASSERT_EQ(enc.encode_status(CanOutputConfig{}, s, f), Status::ok);
  EXPECT_EQ(f.data[2] & 0x0FU, 3U);   // WeatherClass bits 16..19
  EXPECT_EQ(f.data[2] >> 4, 1U);      // SystemState VALID
  EXPECT_EQ(f.data[7] & 0x10U, 0U);   // WeatherValid bit 60
  StatusSignals sig;
  ASSERT_TRUE(unpack_status(f, CanOutputConfig{}, sig));
  EXPECT_EQ(sig.weather_class, kCanClassNotAssessable);
  EXPECT_EQ(sig.confidence_half_percent, kCanConfidenceNotAvailable);
  EXPECT_EQ(sig.mor_m, kCanMorNotAvailable);
  EXPECT_EQ(sig.rain_rate_0p1_mm_h, kCanRainRateNotAvailable);
  EXPECT_FALSE(sig.weather_valid);
}

TEST(CanMessages, NoveltyPageRoundTripsAndSaturates) {
  DiagnosticCounters c;
  c.not_assessable_frames = 70001;
  c.last_novelty_distance_q16 = (812 << 16) + 40000;  // 812.6 -> 813
  c.last_novelty_reason = static_cast<std::uint8_t>(NoveltyReason::feature_range);
  c.last_novelty_feature = 33;
  CanMessageEncoder enc;
  CanFrame f;
  ASSERT_EQ(enc.encode_diagnostics_page(CanOutputConfig{}, c, DiagPage::novelty, f), Status::ok);
  EXPECT_EQ(f.data[2], 6U);
  DiagPage page;
  DiagnosticCounters got;
  ASSERT_TRUE(unpack_diagnostics(f, CanOutputConfig{}, page, got));
  EXPECT_EQ(page, DiagPage::novelty);
  EXPECT_EQ(got.not_assessable_frames, 70001U % 65536U);
  EXPECT_EQ(got.last_novelty_distance_q16, 813 << 16);
  EXPECT_EQ(got.last_novelty_reason, 2U);
  EXPECT_EQ(got.last_novelty_feature, 33U);
  c.last_novelty_distance_q16 = INT32_MAX;
  ASSERT_EQ(enc.encode_diagnostics_page(CanOutputConfig{}, c, DiagPage::novelty, f), Status::ok);
  ASSERT_TRUE(unpack_diagnostics(f, CanOutputConfig{}, page, got));
  EXPECT_EQ(got.last_novelty_distance_q16, kDiagNoveltyDistanceMax << 16);
  EXPECT_EQ(got.last_novelty_reason, 2U);  // the saturated distance leaves the reason intact
}

TEST(CanMessages, DegradedInputBeforeAnyClassSendsNotAvailable) {
  WeatherStatus s = fog_status();
  s.state = SystemState::degraded_input;
  s.valid = false;  // packet loss from the start: no class yet
  const StatusSignals sig = status_signals(s);
  EXPECT_EQ(sig.system_state, 2);
  EXPECT_FALSE(sig.weather_valid);
  EXPECT_EQ(sig.weather_class, kCanClassNotAvailable);
  EXPECT_EQ(sig.confidence_half_percent, kCanConfidenceNotAvailable);
  EXPECT_EQ(sig.mor_m, kCanMorNotAvailable);
  EXPECT_EQ(sig.rain_rate_0p1_mm_h, kCanRainRateNotAvailable);
}

TEST(CanMessages, QuantitiesFrameBytesAsDocumented) {
  const CanOutputConfig config;
  CanMessageEncoder enc;
  WeatherStatus s = fog_status();
  s.mor_interval_available = true;
  s.mor_low_m = 51;    // 0x033
  s.mor_high_m = 140;  // 0x08C
  CanFrame f;
  ASSERT_EQ(enc.encode_quantities(config, s, f), Status::ok);
  EXPECT_EQ(f.id, 0x5A2U);
  EXPECT_EQ(f.dlc, 8);
  // counter 0 | MorLow 0x033 at bit 16 | MorHigh 0x08C at 28 | rain low, high n/a 0xFFF.
  const std::array<std::uint8_t, 7> expected_tail = {0x00, 0x33, 0xC0, 0x08, 0xFF, 0xFF, 0xFF};
  for (std::size_t i = 1; i < 8; ++i) EXPECT_EQ(f.data[i], expected_tail[i - 1]) << "byte " << i;
  EXPECT_EQ(f.data[0], reference_p1_crc(0x05A2, f.data));
}

TEST(CanMessages, QuantitiesRoundTripAvailabilityAndOwnCounter) {
  const CanOutputConfig config;
  CanMessageEncoder enc;
  E2eProfile1Receiver rx;
  for (int i = 0; i < 40; ++i) {
    WeatherStatus s = fog_status();
    s.weather = static_cast<WeatherClass>(i % 3);
    s.valid = i % 7 != 3;
    s.mor_available = s.weather == WeatherClass::fog;
    s.mor_interval_available = s.mor_available && i % 5 != 0;
    s.mor_low_m = i * 50;
    s.mor_high_m = i * 150;  // saturates at 4094 from i = 28
    s.rain_rate_available = s.weather == WeatherClass::rain;
    s.rain_interval_available = s.rain_rate_available && i % 5 != 1;
    s.rain_low_q8 = static_cast<std::uint16_t>(i * 128);        // i / 2 mm/h
    s.rain_high_q8 = static_cast<std::uint16_t>(i * 256 + 128);  // i + 0.5 mm/h
    CanFrame status_frame;
    ASSERT_EQ(enc.encode_status(config, s, status_frame), Status::ok);  // its own counter
    CanFrame f;
    ASSERT_EQ(enc.encode_quantities(config, s, f), Status::ok);
    EXPECT_EQ(rx.check(quantities_e2e_config(config), f.data.data(), f.dlc),
              i == 0 ? E2eCheckStatus::initial : E2eCheckStatus::ok) << i;
    QuantitySignals q;
    ASSERT_TRUE(unpack_quantities(f, config, q));
    EXPECT_EQ(q.alive_counter, i % 15);
    const bool mor = s.valid && s.mor_interval_available;
    const bool rain = s.valid && s.rain_interval_available;
    EXPECT_EQ(q.mor_low_m, mor ? i * 50 : 4095) << i;
    EXPECT_EQ(q.mor_high_m, mor ? std::min(i * 150, 4094) : 4095) << i;
    EXPECT_EQ(q.rain_low_0p1_mm_h, rain ? i * 5 : 4095) << i;
    EXPECT_EQ(q.rain_high_0p1_mm_h, rain ? i * 10 + 5 : 4095) << i;
  }
  CanFrame f;
  ASSERT_EQ(enc.encode_quantities(config, fog_status(), f), Status::ok);
  QuantitySignals q;
  StatusSignals not_quantities;
  EXPECT_FALSE(unpack_status(f, config, not_quantities));  // a quantities frame
  f.id = config.status_id;
  EXPECT_FALSE(unpack_quantities(f, config, q));  // another message
  CanOutputConfig clash;
  clash.quantities_id = clash.diagnostics_id;
  EXPECT_EQ(validate(clash), Status::invalid_argument);
  clash = {};
  clash.quantities_data_id = clash.status_data_id;
  EXPECT_EQ(validate(clash), Status::invalid_argument);
}

TEST(CanMessages, DiagnosticsPagesRotateAndRoundTrip) {
  CanOutputConfig config;
  config.extended_ids = true;
  config.status_id = 0x18FF5A00;
  config.diagnostics_id = 0x18FF5A01;
  DiagnosticCounters c;
  c.datagrams = 0x12345678;
  c.missing_packets = 70000;
  c.malformed_datagrams = 300;
  c.frames = 4242;
  c.incomplete_frames = 17;
  c.loss_permille = 203;  // 20.3 % -> 41 x 0.5 %
  c.frames_classified = 4000;
  c.roi_points = 100000;  // saturates at 65535
  c.saturated_features = 3;
  c.deadline_misses = 2;
  c.can_send_busy = 9;
  c.can_send_failed = 1;
  c.datagram_budget_exhausted = 5;
  c.frames_superseded = 6;
  c.model_check = 4;
  CanMessageEncoder enc;
  E2eProfile1Receiver rx;
  DiagnosticCounters got;
  for (int i = 0; i < 2 * kDiagPageCount; ++i) {
    CanFrame f;
    ASSERT_EQ(enc.encode_diagnostics(config, c, f), Status::ok);
    EXPECT_TRUE(f.extended);
    EXPECT_EQ(f.id, 0x18FF5A01U);
    EXPECT_TRUE(e2e_data_usable(rx.check(diagnostics_e2e_config(config), f.data.data(), 8)));
    DiagPage page;
    ASSERT_TRUE(unpack_diagnostics(f, config, page, got));
    EXPECT_EQ(static_cast<int>(page), i % kDiagPageCount);
    StatusSignals not_status;
    EXPECT_FALSE(unpack_status(f, config, not_status));
  }
  EXPECT_EQ(got.datagrams, 0x5678U);
  EXPECT_EQ(got.missing_packets, 70000U % 65536U);
  EXPECT_EQ(got.malformed_datagrams, 300U % 256U);
  EXPECT_EQ(got.frames, 4242U);
  EXPECT_EQ(got.incomplete_frames, 17U);
  EXPECT_EQ(got.loss_permille, 205);
  EXPECT_EQ(got.frames_classified, 4000U);
  EXPECT_EQ(got.roi_points, 65535U);
  EXPECT_EQ(got.saturated_features, 3);
  EXPECT_EQ(got.deadline_misses, 2U);
  EXPECT_EQ(got.can_send_busy, 9U);
  EXPECT_EQ(got.can_send_failed, 1U);
  EXPECT_EQ(got.datagram_budget_exhausted, 5U);
  EXPECT_EQ(got.frames_superseded, 6U);
  EXPECT_EQ(got.model_check, 4);
}

TEST(CanMessages, ConfigChecks) {
  CanOutputConfig c;
  EXPECT_EQ(validate(c), Status::ok);
  c.status_id = 0x800;  // not 11-bit
  EXPECT_EQ(validate(c), Status::invalid_argument);
  c = {};
  c.diagnostics_id = c.status_id;
  EXPECT_EQ(validate(c), Status::invalid_argument);
  c = {};
  c.diagnostics_data_id = c.status_data_id;
  EXPECT_EQ(validate(c), Status::invalid_argument);
  c = {};
  c.status_cycle_us = 0;
  EXPECT_EQ(validate(c), Status::invalid_argument);
  CanMessageEncoder enc;
  CanFrame f;
  EXPECT_EQ(enc.encode_status(c, WeatherStatus{}, f), Status::invalid_argument);
  // A wrong length or identifier is not a status frame.
  ASSERT_EQ(enc.encode_status(CanOutputConfig{}, WeatherStatus{}, f), Status::ok);
  StatusSignals s;
  f.dlc = 7;
  EXPECT_FALSE(unpack_status(f, CanOutputConfig{}, s));
}

}  // namespace
}  // namespace lidarwx
