// Hysteresis on the weather class (latency exactly as documented in weather_hysteresis.hpp),
// smoothing, and the system state machine of weather_status.hpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "lidarwx/exponential_smoother.hpp"
#include "lidarwx/weather_hysteresis.hpp"
#include "lidarwx/weather_status.hpp"

namespace lidarwx {
namespace {

constexpr WeatherClass C = WeatherClass::clear;
constexpr WeatherClass R = WeatherClass::rain;
constexpr WeatherClass F = WeatherClass::fog;
constexpr std::uint16_t kSure = 60000;

// Index (1-based) of the frame at which the reported class first changed, 0 if never.
int frame_of_change(WeatherHysteresis& h, const std::vector<WeatherClass>& frames,
                    std::uint16_t confidence = kSure) {
  const WeatherClass start = h.reported();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const bool changed = h.add_frame(frames[i], confidence);
    EXPECT_EQ(changed, h.reported() != start) << "frame " << i + 1;
    if (changed) return static_cast<int>(i + 1);
  }
  return 0;
}

std::vector<WeatherClass> repeat(WeatherClass c, int n) { return std::vector<WeatherClass>(n, c); }

HysteresisConfig config(int enter, int leave, int sw) {
  HysteresisConfig c;
  c.enter_frames = static_cast<std::uint8_t>(enter);
  c.leave_frames = static_cast<std::uint8_t>(leave);
  c.switch_frames = static_cast<std::uint8_t>(sw);
  return c;
}

TEST(WeatherHysteresis, EntersAfterExactlyEnterFramesAndLeavesAfterExactlyLeaveFrames) {
  for (const HysteresisConfig cfg : {config(3, 30, 10), config(1, 5, 2), config(7, 100, 12)}) {
    WeatherHysteresis h;
    h.reset(cfg, C);
    EXPECT_EQ(frame_of_change(h, repeat(C, 50)), 0);
    EXPECT_EQ(frame_of_change(h, repeat(F, 300)), cfg.enter_frames);
    EXPECT_EQ(h.reported(), F);
    EXPECT_EQ(frame_of_change(h, repeat(R, 300)), cfg.switch_frames);
    EXPECT_EQ(h.reported(), R);
    EXPECT_EQ(frame_of_change(h, repeat(C, 300)), cfg.leave_frames);
    EXPECT_EQ(h.reported(), C);
    EXPECT_EQ(frame_of_change(h, repeat(R, 300)), cfg.enter_frames);
    EXPECT_EQ(frame_of_change(h, repeat(F, 300)), cfg.switch_frames);
    EXPECT_EQ(frame_of_change(h, repeat(C, 300)), cfg.leave_frames);
  }
  EXPECT_EQ(hysteresis_threshold(config(3, 30, 10), C, F), 3);
  EXPECT_EQ(hysteresis_threshold(config(3, 30, 10), R, C), 30);
  EXPECT_EQ(hysteresis_threshold(config(3, 30, 10), F, R), 10);
  EXPECT_EQ(hysteresis_threshold(config(3, 30, 10), F, F), 0);
}

TEST(WeatherHysteresis, IsolatedOutliersAndShortBurstsNeverChangeTheClass) {
  const HysteresisConfig cfg = config(3, 30, 10);
  WeatherHysteresis h;
  h.reset(cfg, C);
  std::vector<WeatherClass> alternating;
  for (int i = 0; i < 200; ++i) alternating.push_back(i % 2 == 0 ? F : C);
  EXPECT_EQ(frame_of_change(h, alternating), 0);
  std::vector<WeatherClass> bursts;  // enter_frames - 1 fog, then enough clear to decay
  for (int i = 0; i < 50; ++i) {
    for (int k = 0; k < cfg.enter_frames - 1; ++k) bursts.push_back(i % 2 ? F : R);
    for (int k = 0; k < cfg.enter_frames - 1; ++k) bursts.push_back(C);
  }
  EXPECT_EQ(frame_of_change(h, bursts), 0);
  EXPECT_EQ(h.reported(), C);
  // In fog, single clear or rain frames do not leave it.
  h.reset(cfg, F);
  std::vector<WeatherClass> in_fog;
  for (int i = 0; i < 300; ++i) in_fog.push_back(i % 2 == 0 ? (i % 4 == 0 ? C : R) : F);
  EXPECT_EQ(frame_of_change(h, in_fog), 0);
}

TEST(WeatherHysteresis, EachNonSupportingFrameDelaysTheChangeByTwoFrames) {
  const HysteresisConfig cfg = config(4, 30, 10);
  for (int k = 0; k <= 3; ++k) {
    WeatherHysteresis h;
    h.reset(cfg, C);
    std::vector<WeatherClass> frames = {F};
    for (int i = 0; i < k; ++i) {
      frames.push_back(C);  // an outlier of the old class after the first fog frame
      frames.push_back(F);
    }
    for (int i = 0; i < 20; ++i) frames.push_back(F);
    EXPECT_EQ(frame_of_change(h, frames), cfg.enter_frames + 2 * k) << k << " outliers";
  }
}

TEST(WeatherHysteresis, LowConfidenceFramesAreNoEvidence) {
  const HysteresisConfig cfg = config(3, 30, 10);
  WeatherHysteresis h;
  h.reset(cfg, C);
  EXPECT_EQ(frame_of_change(h, repeat(F, 100), static_cast<std::uint16_t>(cfg.min_confidence_q16 - 1)), 0);
  EXPECT_EQ(frame_of_change(h, repeat(F, 100), cfg.min_confidence_q16), cfg.enter_frames);
}

TEST(WeatherHysteresis, NoClassAtStartAndTheFirstClassClearIncludedNeedsEnterFrames) {
  for (const HysteresisConfig cfg : {config(3, 30, 10), config(1, 5, 2), config(7, 100, 12)}) {
    for (const WeatherClass first : {C, R, F}) {
      WeatherHysteresis h;
      h.reset(cfg);
      EXPECT_FALSE(h.has_class());
      for (int i = 1; i < cfg.enter_frames; ++i) {
        EXPECT_FALSE(h.add_frame(first, kSure)) << i;
        EXPECT_FALSE(h.has_class()) << i;
      }
      EXPECT_TRUE(h.add_frame(first, kSure));
      EXPECT_TRUE(h.has_class());
      EXPECT_EQ(h.reported(), first);
      // From then on the ordinary thresholds apply (clear -> fog: enter_frames).
      if (first == C) {
        EXPECT_EQ(frame_of_change(h, repeat(F, 300)), cfg.enter_frames);
      }
    }
  }
  // Disagreeing or unsure frames from the start establish nothing.
  const HysteresisConfig cfg = config(3, 30, 10);
  WeatherHysteresis h;
  h.reset(cfg);
  for (int i = 0; i < 200; ++i) EXPECT_FALSE(h.add_frame(i % 2 == 0 ? F : C, kSure));
  for (int i = 0; i < 200; ++i) {
    EXPECT_FALSE(h.add_frame(F, static_cast<std::uint16_t>(cfg.min_confidence_q16 - 1)));
  }
  EXPECT_FALSE(h.has_class());
  // An outlier costs two frames, as after a known class.
  h.reset(cfg);
  EXPECT_FALSE(h.add_frame(F, kSure));
  EXPECT_FALSE(h.add_frame(C, kSure));
  EXPECT_EQ(frame_of_change(h, repeat(F, 10)), cfg.enter_frames);
  EXPECT_EQ(h.reported(), F);
}

TEST(ExponentialSmoother, StepResponseFollowsTheGeometricLaw) {
  for (int shift_value : {0, 1, 2, 4}) {
    const auto shift = static_cast<std::uint8_t>(shift_value);
    ExponentialSmoother s;
    EXPECT_FALSE(s.has_value());
    s.add(1000, shift);
    EXPECT_EQ(s.value(), 1000);
    for (int n = 1; n <= 20; ++n) {
      s.add(5000, shift);
      const double expected = 5000.0 - 4000.0 * std::pow(1.0 - std::ldexp(1.0, -shift), n);
      EXPECT_NEAR(s.value(), expected, 2.0) << "shift " << int(shift) << " n " << n;
    }
  }
}

// ---- the status tracker ------------------------------------------------------------------

FrameInfo frame(std::uint32_t index, bool complete, std::uint32_t missing = 0) {
  FrameInfo f;
  f.index = index;
  f.begun_at_cut = true;
  f.ended_at_cut = true;
  f.packets = 75;
  f.missing_packets = missing;
  // A lost packet leaves a gap of its 4.8 deg plus one 0.2 deg step.
  f.coverage_cdeg = complete ? 36000U : 36000U - 500U * std::max<std::uint32_t>(missing, 1U);
  f.complete = complete;
  return f;
}

WeatherDecision decision(WeatherClass cls, std::uint16_t p = kSure, std::int32_t mor = 0,
                         std::uint16_t rain_q8 = 0) {
  WeatherDecision d;
  d.cls = cls;
  d.confidence_q16 = p;
  d.probability_q16 = {static_cast<std::uint16_t>((65536 - p) / 2),
                       static_cast<std::uint16_t>((65536 - p) / 2),
                       static_cast<std::uint16_t>((65536 - p) / 2)};
  d.probability_q16[static_cast<std::size_t>(cls)] = p;
  d.mor_m = mor;
  d.rain_rate_q8 = rain_q8;
  return d;
}

class Tracker : public ::testing::Test {
 protected:
  void SetUp() override {
    tracker.set_model(true, kHeadLog2Mor | kHeadRainRate);
    ASSERT_EQ(tracker.configure(cfg), Status::ok);
  }
  // One frame per 100 ms with packets, then update().
  void run(int frames, WeatherClass cls, bool complete = true, std::uint32_t missing = 0,
           std::int32_t mor = 0, std::uint16_t rain = 0) {
    for (int i = 0; i < frames; ++i) {
      now += 100000;
      tracker.note_packet(now);
      const WeatherDecision d = decision(cls, kSure, mor, rain);
      tracker.note_frame(frame(next_index++, complete, missing), &d);
      tracker.update(now);
    }
  }
  StatusTrackerConfig cfg{};
  StatusTracker tracker;
  MonotonicUs now = 1000000;
  std::uint32_t next_index = 1;
};

TEST_F(Tracker, InitUntilEnterFramesOfEvidenceAgreeThenValid) {
  tracker.update(now);
  EXPECT_EQ(tracker.status().state, SystemState::init);
  EXPECT_FALSE(tracker.status().valid);
  FrameInfo startup = frame(0, false);
  startup.begun_at_cut = false;
  tracker.note_frame(startup, nullptr);
  run(cfg.hysteresis.enter_frames - 1, C);
  EXPECT_EQ(tracker.status().state, SystemState::init);
  EXPECT_FALSE(tracker.status().valid);
  run(1, C);
  EXPECT_EQ(tracker.status().state, SystemState::valid);
  EXPECT_TRUE(tracker.status().valid);
  EXPECT_EQ(tracker.status().weather, C);
  EXPECT_EQ(tracker.status().confidence_q16, kSure);
  EXPECT_EQ(tracker.status().evidence_frames, cfg.hysteresis.enter_frames);
  // Incomplete frames then: DEGRADED_INPUT with the class held; good frames again: VALID.
  run(cfg.degraded_incomplete_frames, C, /*complete=*/false, 5);
  EXPECT_EQ(tracker.status().state, SystemState::degraded_input);
  EXPECT_TRUE(tracker.status().valid);
  run(cfg.quality_window_frames, C);
  EXPECT_EQ(tracker.status().state, SystemState::valid);
}

// Issue 13, defect 3: in fog, the first frames went out as VALID, clear, confidence 0.
TEST_F(Tracker, FogFromTheStartHasNoWeatherUntilEnterFramesOfFog) {
  tracker.update(now);
  for (int i = 1; i < cfg.hysteresis.enter_frames; ++i) {
    run(1, F, true, 0, 80);
    EXPECT_EQ(tracker.status().state, SystemState::init) << i;
    EXPECT_FALSE(tracker.status().valid) << i;
    EXPECT_FALSE(tracker.status().mor_available) << i;
  }
  run(1, F, true, 0, 80);
  EXPECT_EQ(tracker.status().state, SystemState::valid);
  EXPECT_TRUE(tracker.status().valid);
  EXPECT_EQ(tracker.status().weather, F);
  EXPECT_EQ(tracker.status().confidence_q16, kSure);
  EXPECT_TRUE(tracker.status().mor_available);
  EXPECT_EQ(tracker.status().mor_m, 80);
}

TEST_F(Tracker, MixedFramesFromTheStartGiveNoWeather) {
  for (int i = 0; i < 20; ++i) {
    run(1, i % 2 == 0 ? F : C);
    EXPECT_EQ(tracker.status().state, SystemState::init) << i;
    EXPECT_FALSE(tracker.status().valid) << i;
  }
}

// Issue 13, defect 2: with 10 % loss from the start every frame is incomplete; the state
// stayed INIT for the whole run.
TEST_F(Tracker, TenPercentLossFromTheStartIsDegradedInputWithinOneSecondWithoutWeather) {
  tracker.update(now);
  FrameInfo startup = frame(0, false, 7);
  startup.begun_at_cut = false;
  tracker.note_frame(startup, nullptr);
  int degraded_at = 0;
  for (int i = 1; i <= 30; ++i) {  // 3 s of frames; 7 or 8 of 75 packets lost
    run(1, F, /*complete=*/false, i % 2 == 0 ? 7U : 8U, 80);
    if (degraded_at == 0 && tracker.status().state == SystemState::degraded_input) {
      degraded_at = i;
    }
    if (degraded_at != 0) {
      EXPECT_EQ(tracker.status().state, SystemState::degraded_input) << i;
    }
    EXPECT_FALSE(tracker.status().valid) << i;  // no frame of evidence yet
    EXPECT_FALSE(tracker.status().mor_available) << i;
  }
  EXPECT_GE(degraded_at, 1);
  EXPECT_LE(degraded_at, 9);  // frames end 200 ms .. 1 s after the first packet
  EXPECT_EQ(tracker.status().evidence_frames, 0U);
  EXPECT_EQ(tracker.status().loss_permille, 60U * 1000U / 660U);  // 4 x 7 + 4 x 8 of 600 + 60
  // The loss ends: complete frames establish the class and the window clears.
  run(cfg.hysteresis.enter_frames, F, true, 0, 80);
  EXPECT_TRUE(tracker.status().valid);
  EXPECT_EQ(tracker.status().weather, F);
  run(cfg.quality_window_frames, F, true, 0, 80);
  EXPECT_EQ(tracker.status().state, SystemState::valid);
}

// Issue 13, defect 2: after an outage with lossy packets the state stayed SENSOR_TIMEOUT.
TEST_F(Tracker, LossyResumeAfterAnOutageIsDegradedInputWithTheClassHeld) {
  run(10, F, true, 0, 80);
  ASSERT_EQ(tracker.status().weather, F);
  tracker.update(now + cfg.sensor_timeout_us);
  ASSERT_EQ(tracker.status().state, SystemState::sensor_timeout);
  now += 2 * cfg.sensor_timeout_us;
  run(1, F, false, 400, 80);  // spans the outage: ignored
  EXPECT_EQ(tracker.status().state, SystemState::sensor_timeout);
  run(1, F, false, 8, 80);    // 10 % loss: above degraded_loss_permille at once
  EXPECT_EQ(tracker.status().state, SystemState::degraded_input);
  EXPECT_TRUE(tracker.status().valid);
  EXPECT_EQ(tracker.status().weather, F);
  EXPECT_EQ(tracker.status().loss_permille, 8U * 1000U / 83U);  // the outage frame is not in it
  run(20, F, false, 8, 80);
  EXPECT_EQ(tracker.status().state, SystemState::degraded_input);
}

TEST_F(Tracker, SlightlyLossyResumeLeavesTheTimeoutAtTheSecondIncompleteFrame) {
  run(10, C);
  tracker.update(now + cfg.sensor_timeout_us);
  now += 2 * cfg.sensor_timeout_us;
  run(1, C, false, 400);  // spans the outage
  run(1, C, false, 2);    // 26 permille: neither evidence nor degraded on its own
  EXPECT_EQ(tracker.status().state, SystemState::sensor_timeout);
  run(1, C, false, 2);    // 2 incomplete frames in the window
  EXPECT_EQ(tracker.status().state, SystemState::degraded_input);
  EXPECT_TRUE(tracker.status().valid);
}

TEST_F(Tracker, TimeoutBeforeAnyPacketThenLossyStartIsDegradedInput) {
  tracker.update(now);
  tracker.update(now + cfg.sensor_timeout_us);
  ASSERT_EQ(tracker.status().state, SystemState::sensor_timeout);
  now += cfg.sensor_timeout_us;
  FrameInfo startup = frame(0, false, 7);
  startup.begun_at_cut = false;
  tracker.note_packet(now);
  tracker.note_frame(startup, nullptr);  // the stream's partial first revolution
  run(1, C, false, 8);  // the first whole revolution counts: 10 % loss
  EXPECT_EQ(tracker.status().state, SystemState::degraded_input);
  EXPECT_FALSE(tracker.status().valid);
}

TEST_F(Tracker, WholeRevolutionsWithinTheEvidenceBoundAreEvidence) {
  // Default bound 20 permille: one packet of 76 lost (13 permille, 5 of 360 deg) is
  // evidence; two (26 permille) are not.
  run(cfg.hysteresis.enter_frames * 4, F, false, 2, 80);
  EXPECT_FALSE(tracker.status().valid);
  EXPECT_EQ(tracker.status().evidence_frames, 0U);
  run(cfg.hysteresis.enter_frames, F, false, 1, 80);
  EXPECT_EQ(tracker.status().state, SystemState::degraded_input);  // still incomplete input
  EXPECT_TRUE(tracker.status().valid);
  EXPECT_EQ(tracker.status().weather, F);
  EXPECT_EQ(tracker.status().evidence_frames, cfg.hysteresis.enter_frames);
}

TEST_F(Tracker, TheEvidenceBoundAppliesToCoverageAndNeedsAWholeRevolution) {
  const std::uint32_t before = tracker.status().evidence_frames;
  const WeatherDecision d = decision(F);
  FrameInfo f = frame(next_index++, false, 0);
  f.coverage_cdeg = 36000U - 720U;  // 20 permille uncovered, nothing missing: evidence
  tracker.note_frame(f, &d);
  EXPECT_EQ(tracker.status().evidence_frames, before + 1U);
  f.index = next_index++;
  f.coverage_cdeg = 36000U - 721U;  // just above
  tracker.note_frame(f, &d);
  EXPECT_EQ(tracker.status().evidence_frames, before + 1U);
  f = frame(next_index++, false, 1);
  f.ended_at_cut = false;  // flushed or forced: not one revolution
  tracker.note_frame(f, &d);
  f = frame(next_index++, false, 1);
  f.begun_at_cut = false;
  tracker.note_frame(f, &d);
  f = frame(next_index++, false, 1);
  f.overlong = true;
  tracker.note_frame(f, &d);
  EXPECT_EQ(tracker.status().evidence_frames, before + 1U);
}

TEST_F(Tracker, TheEvidenceBoundIsConfigurable) {
  cfg.evidence_max_loss_permille = 0;  // complete frames only
  ASSERT_EQ(tracker.configure(cfg), Status::ok);
  run(cfg.hysteresis.enter_frames * 4, F, false, 1, 80);
  EXPECT_FALSE(tracker.status().valid);
  EXPECT_EQ(tracker.status().state, SystemState::degraded_input);
  cfg.evidence_max_loss_permille = 100;  // 10 %: 7 of 82 packets, 35 of 360 deg
  ASSERT_EQ(tracker.configure(cfg), Status::ok);
  run(cfg.hysteresis.enter_frames, F, false, 7, 80);
  EXPECT_EQ(tracker.status().state, SystemState::degraded_input);
  EXPECT_TRUE(tracker.status().valid);
  EXPECT_EQ(tracker.status().weather, F);
}

TEST_F(Tracker, WeatherFollowsTheHysteresisOnlyWithCompleteFrames) {
  run(10, C);
  run(cfg.hysteresis.enter_frames * 5, F, /*complete=*/false, 3);
  EXPECT_EQ(tracker.status().weather, C);  // incomplete frames are no evidence
  EXPECT_EQ(tracker.status().state, SystemState::degraded_input);
  run(cfg.hysteresis.enter_frames - 1, F, true, 0, 80);
  EXPECT_EQ(tracker.status().weather, C);
  EXPECT_FALSE(tracker.status().mor_available);
  run(1, F, true, 0, 80);
  EXPECT_EQ(tracker.status().weather, F);
  EXPECT_TRUE(tracker.status().mor_available);
  EXPECT_EQ(tracker.status().mor_m, 80);  // restarted at the change: the entering frame
  run(1, F, true, 0, 40);
  EXPECT_EQ(tracker.status().mor_m, 70);  // 80 + (40 - 80) / 4
  EXPECT_FALSE(tracker.status().rain_rate_available);
  run(cfg.hysteresis.switch_frames, R, true, 0, 0, 5 * 256);
  EXPECT_EQ(tracker.status().weather, R);
  EXPECT_FALSE(tracker.status().mor_available);
  EXPECT_EQ(tracker.status().mor_m, 0);
  EXPECT_TRUE(tracker.status().rain_rate_available);
  EXPECT_EQ(tracker.status().rain_rate_q8, 5 * 256);
  run(cfg.hysteresis.leave_frames - 1, C);
  EXPECT_EQ(tracker.status().weather, R);
  run(1, C);
  EXPECT_EQ(tracker.status().weather, C);
  EXPECT_FALSE(tracker.status().rain_rate_available);
}

TEST_F(Tracker, RegressionOutputsNeedTheirHead) {
  tracker.set_model(true, 0);
  run(10, F, true, 0, 80);
  EXPECT_EQ(tracker.status().weather, F);
  EXPECT_FALSE(tracker.status().mor_available);
  EXPECT_EQ(tracker.status().mor_m, 0);
}

// Intervals: smoothed like the point value, reported with it, only with the model's flag.
TEST_F(Tracker, IntervalsFollowTheirPointValueAndNeedTheIntervalFlag) {
  auto feed = [&](int frames, WeatherClass cls, std::int32_t mor, std::int32_t mor_lo,
                  std::int32_t mor_hi, std::uint16_t rain, std::uint16_t rain_lo,
                  std::uint16_t rain_hi) {
    for (int i = 0; i < frames; ++i) {
      now += 100000;
      tracker.note_packet(now);
      WeatherDecision d = decision(cls, kSure, mor, rain);
      d.mor_low_m = mor_lo;
      d.mor_high_m = mor_hi;
      d.rain_low_q8 = rain_lo;
      d.rain_high_q8 = rain_hi;
      tracker.note_frame(frame(next_index++, true), &d);
      tracker.update(now);
    }
  };
  // Heads without intervals: the point values only.
  feed(10, F, 80, 40, 160, 0, 0, 0);
  EXPECT_TRUE(tracker.status().mor_available);
  EXPECT_FALSE(tracker.status().mor_interval_available);
  EXPECT_EQ(tracker.status().mor_low_m, 0);
  EXPECT_EQ(tracker.status().mor_high_m, 0);
  // With the flag: the same smoother state as the point (reset at the class change).
  tracker.set_model(true, kHeadLog2Mor | kHeadRainRate | kHeadIntervals);
  EXPECT_TRUE(tracker.status().mor_interval_available);
  EXPECT_EQ(tracker.status().mor_low_m, 40);
  EXPECT_EQ(tracker.status().mor_high_m, 160);
  feed(1, F, 40, 20, 80, 0, 0, 0);
  EXPECT_EQ(tracker.status().mor_m, 70);       // 80 + (40 - 80) / 4
  EXPECT_EQ(tracker.status().mor_low_m, 35);   // 40 + (20 - 40) / 4
  EXPECT_EQ(tracker.status().mor_high_m, 140); // 160 + (80 - 160) / 4
  EXPECT_FALSE(tracker.status().rain_interval_available);
  // Rain: the MOR interval goes with the MOR; the rain interval starts at the change.
  feed(cfg.hysteresis.switch_frames, R, 0, 0, 0, 10 * 256, 4 * 256, 20 * 256);
  EXPECT_EQ(tracker.status().weather, R);
  EXPECT_FALSE(tracker.status().mor_interval_available);
  EXPECT_EQ(tracker.status().mor_low_m, 0);
  EXPECT_TRUE(tracker.status().rain_interval_available);
  EXPECT_EQ(tracker.status().rain_low_q8, 4 * 256);
  EXPECT_EQ(tracker.status().rain_high_q8, 20 * 256);
  EXPECT_LE(tracker.status().rain_low_q8, tracker.status().rain_rate_q8);
  EXPECT_LE(tracker.status().rain_rate_q8, tracker.status().rain_high_q8);
  // Not valid (sensor time-out): no interval, as no point value.
  now += cfg.sensor_timeout_us;
  tracker.update(now);
  EXPECT_EQ(tracker.status().state, SystemState::sensor_timeout);
  EXPECT_FALSE(tracker.status().rain_rate_available);
  EXPECT_FALSE(tracker.status().rain_interval_available);
  EXPECT_EQ(tracker.status().rain_low_q8, 0U);
  EXPECT_EQ(tracker.status().rain_high_q8, 0U);
  // The flag without the rain head gives no rain interval.
  feed(3, R, 0, 0, 0, 10 * 256, 4 * 256, 20 * 256);
  tracker.set_model(true, kHeadLog2Mor | kHeadIntervals);
  EXPECT_FALSE(tracker.status().rain_interval_available);
}

TEST_F(Tracker, ConfidenceIsTheSmoothedProbabilityOfTheReportedClass) {
  run(10, C);
  EXPECT_EQ(tracker.status().confidence_q16, kSure);
  // A fog frame: the probability of clear is (65536 - kSure) / 2.
  run(1, F);
  const double expected = kSure + ((65536 - kSure) / 2 - kSure) / 4.0;
  EXPECT_NEAR(tracker.status().confidence_q16, expected, 1.0);
}

TEST_F(Tracker, SensorTimeoutExactlyAfterTheConfiguredTimeAndRecoveryNeedsACompleteFrame) {
  run(10, C);
  const MonotonicUs last_packet = now;
  tracker.update(last_packet + cfg.sensor_timeout_us - 1);
  EXPECT_EQ(tracker.status().state, SystemState::valid);
  tracker.update(last_packet + cfg.sensor_timeout_us);
  EXPECT_EQ(tracker.status().state, SystemState::sensor_timeout);
  EXPECT_FALSE(tracker.status().valid);
  now = last_packet + 2 * cfg.sensor_timeout_us;
  // Packets again, first frame spans the outage (incomplete): still timed out.
  run(1, C, false, 400);
  EXPECT_EQ(tracker.status().state, SystemState::sensor_timeout);
  run(1, C);
  EXPECT_EQ(tracker.status().state, SystemState::valid);  // the outage frame is not in the window
  EXPECT_EQ(tracker.status().loss_permille, 0);
}

TEST_F(Tracker, TimeoutWithoutAnyPacketRunsFromTheFirstUpdate) {
  tracker.update(5000);
  tracker.update(5000 + cfg.sensor_timeout_us - 1);
  EXPECT_EQ(tracker.status().state, SystemState::init);
  tracker.update(5000 + cfg.sensor_timeout_us);
  EXPECT_EQ(tracker.status().state, SystemState::sensor_timeout);
}

TEST_F(Tracker, PacketLossAboveTheThresholdIsDegradedInput) {
  run(10, C);
  // One frame with loss just above the threshold over the window (8 x 75 received).
  const std::uint32_t received = 75U * cfg.quality_window_frames;
  std::uint32_t missing = 1;
  while (missing * 1000U / (received + missing) <= cfg.degraded_loss_permille) ++missing;
  run(1, C, false, missing);
  EXPECT_EQ(tracker.status().state, SystemState::degraded_input);
  EXPECT_TRUE(tracker.status().valid);
  EXPECT_EQ(tracker.status().loss_permille, missing * 1000U / (received + missing));
  run(cfg.quality_window_frames - 1, C);
  EXPECT_EQ(tracker.status().state, SystemState::degraded_input);  // still in the window
  run(1, C);
  EXPECT_EQ(tracker.status().state, SystemState::valid);
}

TEST_F(Tracker, FaultAndModelMismatchOverrideEverything) {
  run(10, C);
  tracker.set_model(false, 0);
  EXPECT_EQ(tracker.status().state, SystemState::model_mismatch);
  EXPECT_FALSE(tracker.status().valid);
  tracker.set_fault(true);
  EXPECT_EQ(tracker.status().state, SystemState::fault);
  tracker.update(now + 10 * cfg.sensor_timeout_us);
  EXPECT_EQ(tracker.status().state, SystemState::fault);
  tracker.set_fault(false);
  EXPECT_EQ(tracker.status().state, SystemState::model_mismatch);
  tracker.set_model(true, 0);
  EXPECT_EQ(tracker.status().state, SystemState::sensor_timeout);
}

WeatherDecision not_assessable_decision(WeatherClass argmax) {
  WeatherDecision d = decision(argmax, kSure, argmax == F ? 80 : 0);
  d.confidence_q16 = 0;
  d.mor_m = 0;
  d.novelty.assessable = false;
  d.novelty.reason = NoveltyReason::distance;
  return d;
}

// Issue 12: frames unlike the training data are evidence for no class. enter_frames of them
// give NotAssessable (state VALID, weather not valid, no confidence or quantities); leaving
// it needs enter_frames agreeing assessable frames.
TEST_F(Tracker, NotAssessableFramesEnterAndLeaveNotAssessable) {
  run(cfg.hysteresis.enter_frames, F, true, 0, 120);
  ASSERT_TRUE(tracker.status().valid);
  ASSERT_EQ(tracker.status().weather, F);
  ASSERT_TRUE(tracker.status().mor_available);
  const WeatherDecision novel = not_assessable_decision(F);  // argmax fog, confidently
  for (int i = 0; i < cfg.hysteresis.enter_frames; ++i) {
    EXPECT_TRUE(tracker.status().valid) << i;
    EXPECT_EQ(tracker.status().weather, F) << i;
    now += 100000;
    tracker.note_packet(now);
    tracker.note_frame(frame(next_index++, true), &novel);
    tracker.update(now);
  }
  const WeatherStatus& s = tracker.status();
  EXPECT_EQ(s.state, SystemState::valid);
  EXPECT_FALSE(s.valid);
  EXPECT_TRUE(s.not_assessable);
  EXPECT_EQ(s.weather, WeatherClass::not_assessable);
  EXPECT_EQ(s.confidence_q16, 0U);
  EXPECT_FALSE(s.mor_available);
  EXPECT_FALSE(s.rain_rate_available);
  EXPECT_EQ(s.not_assessable_frames, cfg.hysteresis.enter_frames);
  // Mixed assessable classes do not leave it; enter_frames agreeing ones do.
  run(1, R);
  run(1, C);
  EXPECT_TRUE(tracker.status().not_assessable);
  run(cfg.hysteresis.enter_frames - 2, C);  // the rain frame cost the clear count one
  EXPECT_TRUE(tracker.status().not_assessable);
  run(1, C);
  EXPECT_FALSE(tracker.status().not_assessable);
  EXPECT_TRUE(tracker.status().valid);
  EXPECT_EQ(tracker.status().weather, C);
  EXPECT_EQ(tracker.status().confidence_q16, kSure);
}

TEST_F(Tracker, NotAssessableFromTheStartAndNotUnderAFault) {
  const WeatherDecision novel = not_assessable_decision(R);
  for (int i = 0; i < cfg.hysteresis.enter_frames; ++i) {
    EXPECT_EQ(tracker.status().state, SystemState::init);
    now += 100000;
    tracker.note_packet(now);
    tracker.note_frame(frame(next_index++, true), &novel);
    tracker.update(now);
  }
  EXPECT_EQ(tracker.status().state, SystemState::valid);
  EXPECT_TRUE(tracker.status().not_assessable);
  EXPECT_FALSE(tracker.status().valid);
  tracker.set_fault(true);
  EXPECT_EQ(tracker.status().state, SystemState::fault);
  EXPECT_FALSE(tracker.status().not_assessable);  // a fault says nothing about the weather
  tracker.set_fault(false);
  EXPECT_TRUE(tracker.status().not_assessable);
  // A single novel frame inside a class is an outlier, as any other.
  run(cfg.hysteresis.enter_frames, C);
  ASSERT_EQ(tracker.status().weather, C);
  now += 100000;
  tracker.note_packet(now);
  tracker.note_frame(frame(next_index++, true), &novel);
  tracker.update(now);
  run(1, C);
  EXPECT_EQ(tracker.status().weather, C);
  EXPECT_TRUE(tracker.status().valid);
}

TEST(WeatherHysteresis, NotAssessableNeedsEnterFramesBothWays) {
  const HysteresisConfig cfg = config(3, 30, 10);
  const WeatherClass N = WeatherClass::not_assessable;
  WeatherHysteresis h;
  h.reset(cfg, F);
  EXPECT_EQ(frame_of_change(h, repeat(N, 50), 65535), cfg.enter_frames);
  EXPECT_EQ(frame_of_change(h, repeat(C, 50)), cfg.enter_frames);  // not leave_frames
  EXPECT_EQ(hysteresis_threshold(cfg, N, R), 3);
  EXPECT_EQ(hysteresis_threshold(cfg, R, N), 3);
  EXPECT_EQ(hysteresis_threshold(cfg, C, N), 3);
}

TEST(TrackerConfig, OutOfRangeValuesAreRefused) {
  StatusTracker t;
  StatusTrackerConfig c;
  EXPECT_EQ(validate(c), Status::ok);
  c.quality_window_frames = kMaxQualityWindowFrames + 1;
  EXPECT_EQ(t.configure(c), Status::invalid_argument);
  c = {};
  c.degraded_incomplete_frames = c.quality_window_frames + 1;
  EXPECT_EQ(validate(c), Status::invalid_argument);
  c = {};
  c.hysteresis.leave_frames = 0;
  EXPECT_EQ(validate(c), Status::invalid_argument);
  c = {};
  c.sensor_timeout_us = 0;
  EXPECT_EQ(validate(c), Status::invalid_argument);
  c = {};
  c.smoothing_shift = kMaxSmoothingShift + 1;
  EXPECT_EQ(validate(c), Status::invalid_argument);
  c = {};
  c.evidence_max_loss_permille = 999;
  EXPECT_EQ(validate(c), Status::ok);
  c.evidence_max_loss_permille = 1000;
  EXPECT_EQ(validate(c), Status::invalid_argument);
}

}  // namespace
}  // namespace lidarwx
