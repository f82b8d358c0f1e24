// The cyclic task end to end with in-memory fakes: cadence and E2E of the status frames,
// the datagram budget, busy and failing sinks, sensor time-out, packet loss, the model.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "lidarwx/cyclic_task.hpp"
#include "lidarwx/linux/capture_reader.hpp"
#include "support/cyclic_fakes.hpp"
#include "support/pipeline_runner.hpp"

namespace lidarwx {
namespace {

using test::RecordingSink;
using test::SentFrame;
using test::SimulatedSensor;

constexpr MonotonicUs kStart = 5000000;  // the executive's clock at the first step
constexpr MonotonicUs kStep = 10000;     // 10 ms executive period

struct Rig {
  Rig() : sensor(kStart) {}
  CyclicTask& task() {
    static CyclicTask instance;  // kCyclicTaskBudgetBytes at most: static, as on the target
    return instance;
  }
  Status configure(const CyclicTaskConfig& c, bool with_model = true) {
    return with_model ? task().configure(c, &model) : task().configure(c);
  }
  // Steps every kStep (plus jitter(k)) until `until`.
  void run_until(MonotonicUs until, MonotonicUs (*jitter)(int) = nullptr) {
    while (now < until) {
      const MonotonicUs t = now + (jitter != nullptr ? jitter(steps) : 0);
      sensor.set_now(t);
      sink.set_now(t);
      reports.push_back(task().step(t, sensor, sink));
      ++steps;
      now += kStep;
    }
  }
  std::vector<SentFrame> status_frames() const { return frames_with_id(config.can.status_id); }
  std::vector<SentFrame> frames_with_id(std::uint32_t id) const {
    std::vector<SentFrame> out;
    for (const SentFrame& f : sink.queued)
      if (f.frame.id == id) out.push_back(f);
    return out;
  }
  StatusSignals decode(const SentFrame& f) const {
    StatusSignals s;
    EXPECT_TRUE(unpack_status(f.frame, config.can, s));
    return s;
  }

  CyclicTaskConfig config{};
  ModelImage model = test::one_feature_model();
  SimulatedSensor sensor;
  RecordingSink sink;
  MonotonicUs now = kStart;
  int steps = 0;
  std::vector<StepReport> reports;
};

TEST(CyclicTask, StatusFramesAtTheCycleTimeWithCounterAndValidCrc) {
  Rig rig;
  ASSERT_EQ(rig.configure(rig.config), Status::ok);
  rig.run_until(kStart + 3000000);
  const auto frames = rig.status_frames();
  const MonotonicUs cycle = rig.config.can.status_cycle_us;
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(3000000 / cycle));
  E2eProfile1Receiver rx;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].time, kStart + static_cast<MonotonicUs>(i) * cycle);
    EXPECT_EQ(frames[i].frame.dlc, 8);
    const E2eCheckStatus e2e =
        rx.check(status_e2e_config(rig.config.can), frames[i].frame.data.data(), 8);
    EXPECT_EQ(e2e, i == 0 ? E2eCheckStatus::initial : E2eCheckStatus::ok) << i;
    EXPECT_EQ(rig.decode(frames[i]).alive_counter, i % 15);
  }
  EXPECT_EQ(rig.decode(frames.front()).system_state, static_cast<int>(SystemState::init));
  const StatusSignals last = rig.decode(frames.back());
  EXPECT_EQ(last.system_state, static_cast<int>(SystemState::valid));
  EXPECT_TRUE(last.weather_valid);
  EXPECT_EQ(last.weather_class, static_cast<int>(WeatherClass::clear));
  EXPECT_GE(last.confidence_half_percent, 190);
  EXPECT_EQ(last.mor_m, kCanMorNotAvailable);  // clear: no MOR

  // Diagnostics at their own period, pages in turn, E2E with their own Data ID.
  const auto diag = rig.frames_with_id(rig.config.can.diagnostics_id);
  ASSERT_EQ(diag.size(), static_cast<std::size_t>(3000000 / rig.config.can.diagnostics_cycle_us));
  E2eProfile1Receiver drx;
  for (std::size_t i = 0; i < diag.size(); ++i) {
    EXPECT_TRUE(e2e_data_usable(
        drx.check(diagnostics_e2e_config(rig.config.can), diag[i].frame.data.data(), 8)));
    DiagPage page;
    DiagnosticCounters c;
    ASSERT_TRUE(unpack_diagnostics(diag[i].frame, rig.config.can, page, c));
    EXPECT_EQ(static_cast<std::size_t>(page), i % kDiagPageCount);
  }
  const TaskCounters& n = rig.task().counters();
  EXPECT_EQ(n.datagrams, rig.sensor.sent());
  EXPECT_GE(n.frames_classified, 28U);  // 10 Hz for 3 s
  EXPECT_EQ(n.status_frames_sent, frames.size());
  EXPECT_EQ(n.send_busy + n.send_failed + n.frames_superseded + n.missed_slots, 0U);
  EXPECT_EQ(rig.task().decode_counters().missing_packets, 0U);
}

TEST(CyclicTask, AbsoluteScheduleDoesNotDriftWithStepJitter) {
  Rig rig;
  rig.config.can.status_cycle_us = 50000;
  ASSERT_EQ(rig.configure(rig.config), Status::ok);
  // Steps 0..7 ms late, changing every step.
  rig.run_until(kStart + 2000000, [](int k) { return MonotonicUs{(k * 3) % 8} * 1000; });
  const auto frames = rig.status_frames();
  ASSERT_EQ(frames.size(), 40U);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const MonotonicUs due = kStart + static_cast<MonotonicUs>(i) * 50000;
    EXPECT_GE(frames[i].time, due) << i;
    EXPECT_LT(frames[i].time, due + kStep) << i;  // sent at the first step after the slot
  }
}

TEST(CyclicTask, DatagramBudgetPerStepIsRespected) {
  Rig rig;
  rig.config.max_datagrams_per_step = 4;  // below the ~7.5 packets per 10 ms
  ASSERT_EQ(rig.configure(rig.config), Status::ok);
  rig.run_until(kStart + 1000000);
  std::uint32_t total = 0;
  int exhausted = 0;
  for (const StepReport& r : rig.reports) {
    EXPECT_LE(r.datagrams, 4);
    EXPECT_EQ(r.datagram_budget_exhausted, r.datagrams == 4);
    exhausted += r.datagram_budget_exhausted ? 1 : 0;
    total += r.datagrams;
  }
  // At the first step only packet 0 has arrived; afterwards the backlog never empties.
  EXPECT_EQ(rig.reports.front().datagrams, 1);
  EXPECT_EQ(total, 1U + 4U * (rig.reports.size() - 1U));
  EXPECT_EQ(rig.task().counters().datagram_budget_exhausted, static_cast<std::uint32_t>(exhausted));
  DiagnosticCounters d = rig.task().diagnostics();
  EXPECT_EQ(d.datagram_budget_exhausted, static_cast<std::uint32_t>(exhausted));
}

TEST(CyclicTask, BusySinkKeepsTheFrameAndRetriesNextStep) {
  Rig rig;
  rig.config.can.diagnostics_cycle_us = 1000000;
  ASSERT_EQ(rig.configure(rig.config), Status::ok);
  rig.run_until(kStart + 200000);  // slots at 0, 100 ms: both sent
  rig.sink.script = {CanSendResult::busy, CanSendResult::busy, CanSendResult::busy};
  rig.run_until(kStart + 400000);
  const auto frames = rig.status_frames();
  ASSERT_EQ(frames.size(), 4U);  // slots 0, 100, 200, 300 ms: none lost
  // The 200 ms frame went out three steps late, unchanged (same counter and CRC).
  EXPECT_EQ(frames[2].time, kStart + 230000);
  std::vector<SentFrame> attempts_at_200;
  for (const SentFrame& a : rig.sink.attempts)
    if (a.frame.id == rig.config.can.status_id && a.time >= kStart + 200000 &&
        a.time <= kStart + 230000)
      attempts_at_200.push_back(a);
  ASSERT_EQ(attempts_at_200.size(), 4U);
  for (const SentFrame& a : attempts_at_200) EXPECT_EQ(a.frame.data, frames[2].frame.data);
  EXPECT_EQ(rig.decode(frames[2]).alive_counter, 2);
  EXPECT_EQ(rig.decode(frames[3]).alive_counter, 3);
  EXPECT_EQ(rig.task().counters().send_busy, 3U);
  int busy_reports = 0;
  for (const StepReport& r : rig.reports) busy_reports += r.send_busy;
  EXPECT_EQ(busy_reports, 3);
}

TEST(CyclicTask, FailedSendsAreDroppedAndLongBusyFramesSuperseded) {
  Rig rig;
  ASSERT_EQ(rig.configure(rig.config), Status::ok);
  rig.run_until(kStart + 100000);
  // Slot 100 ms: failed (status); then busy for 12 steps: the 200 ms frame is replaced.
  rig.sink.script = {CanSendResult::failed, CanSendResult::queued};
  rig.sink.script.insert(rig.sink.script.end(), 12, CanSendResult::busy);
  rig.run_until(kStart + 500000);
  const TaskCounters& n = rig.task().counters();
  EXPECT_EQ(n.send_failed, 1U);
  EXPECT_GE(n.frames_superseded, 1U);
  EXPECT_EQ(n.send_busy, 12U);
  // The receiver sees the lost counters as a gap, never a repetition.
  E2eProfile1Config e2e = status_e2e_config(rig.config.can);
  e2e.max_delta_counter = 3;
  E2eProfile1Receiver rx;
  for (const SentFrame& f : rig.status_frames()) {
    const E2eCheckStatus s = rx.check(e2e, f.frame.data.data(), 8);
    EXPECT_TRUE(e2e_data_usable(s)) << to_string(s);
  }
}

TEST(CyclicTask, NoPacketsForTheTimeoutGivesSensorTimeout) {
  Rig rig;
  ASSERT_EQ(rig.configure(rig.config), Status::ok);
  rig.sensor.outage_from = kStart + 2000000;
  rig.sensor.outage_until = kStart + 4000000;
  rig.run_until(kStart + 3000000);
  const MonotonicUs last_rx = rig.sensor.last_receive_time();
  const MonotonicUs timeout_at = last_rx + rig.config.tracker.sensor_timeout_us;
  const MonotonicUs cycle = rig.config.can.status_cycle_us;
  // The first status slot at or after the time-out (slots lie on the step grid here).
  const MonotonicUs first_slot = kStart + ((timeout_at - kStart + cycle - 1) / cycle) * cycle;
  for (const SentFrame& f : rig.status_frames()) {
    const StatusSignals s = rig.decode(f);
    if (f.time < kStart + 1000000) continue;  // settling
    if (f.time < first_slot) {
      EXPECT_EQ(s.system_state, static_cast<int>(SystemState::valid)) << f.time - kStart;
    } else {
      EXPECT_EQ(s.system_state, static_cast<int>(SystemState::sensor_timeout)) << f.time - kStart;
      EXPECT_FALSE(s.weather_valid);
      EXPECT_EQ(s.weather_class, kCanClassNotAvailable);
    }
  }
  EXPECT_EQ(rig.task().status().state, SystemState::sensor_timeout);
  // Packets again: a complete frame later the status is valid again.
  rig.run_until(kStart + 4500000);
  EXPECT_EQ(rig.task().status().state, SystemState::valid);
}

TEST(CyclicTask, TwentyPercentPacketLossIsDegradedInputWhileFramesAreStillClassified) {
  Rig rig;
  ASSERT_EQ(rig.configure(rig.config), Status::ok);
  rig.run_until(kStart + 1000000);
  EXPECT_EQ(rig.task().status().state, SystemState::valid);
  const std::uint32_t classified_before = rig.task().counters().frames_classified;
  rig.sensor.drop_every = 5;
  rig.run_until(kStart + 3000000);
  const WeatherStatus& s = rig.task().status();
  EXPECT_EQ(s.state, SystemState::degraded_input);
  EXPECT_TRUE(s.valid);
  EXPECT_EQ(s.weather, WeatherClass::clear);
  EXPECT_NEAR(s.loss_permille, 200, 20);
  EXPECT_GE(rig.task().counters().frames_classified - classified_before, 18U);  // ~20 frames
  EXPECT_EQ(rig.decode(rig.status_frames().back()).system_state,
            static_cast<int>(SystemState::degraded_input));
  DiagPage page;
  DiagnosticCounters d;
  for (const SentFrame& f : rig.frames_with_id(rig.config.can.diagnostics_id))
    ASSERT_TRUE(unpack_diagnostics(f.frame, rig.config.can, page, d));
  EXPECT_GT(d.missing_packets, 0U);
  EXPECT_GT(d.incomplete_frames, 0U);
}

TEST(CyclicTask, FogSceneIsReportedWithMorAfterTheEnterHysteresis) {
  Rig rig;
  ASSERT_EQ(rig.configure(rig.config), Status::ok);
  rig.run_until(kStart + 1000000);
  rig.sensor.distance_raw = 2500;  // 5 m: fog for the model
  const MonotonicUs fog_from = rig.now;
  rig.run_until(kStart + 2000000);
  MonotonicUs reported_at = 0;
  for (const SentFrame& f : rig.status_frames()) {
    const StatusSignals s = rig.decode(f);
    if (s.weather_class == static_cast<int>(WeatherClass::fog) && reported_at == 0) {
      reported_at = f.time;
      EXPECT_EQ(s.mor_m, 60);
    }
  }
  ASSERT_NE(reported_at, 0);
  // Worst case (docs/can.md): (enter + 1) revolutions + one status cycle + one step.
  const MonotonicUs bound = (rig.config.tracker.hysteresis.enter_frames + 1) * 100000 +
                            rig.config.can.status_cycle_us + kStep;
  EXPECT_LE(reported_at - fog_from, bound);
  EXPECT_GE(reported_at - fog_from, rig.config.tracker.hysteresis.enter_frames * 100000 - 50000);
}

TEST(CyclicTask, FogFromTheStartIsNeverReportedAsClear) {
  // Issue 13, defect 3: the first two frames went out as WeatherValid 1, Valid, Clear, 0 %.
  Rig rig;
  rig.sensor.distance_raw = 2500;  // 5 m: fog for the model, from the first packet
  ASSERT_EQ(rig.configure(rig.config), Status::ok);
  rig.run_until(kStart + 2000000);
  MonotonicUs first_valid = 0;
  for (const SentFrame& f : rig.status_frames()) {
    const StatusSignals s = rig.decode(f);
    if (!s.weather_valid) {
      EXPECT_EQ(first_valid, 0) << "valid again lost at " << f.time - kStart;
      EXPECT_EQ(s.system_state, static_cast<int>(SystemState::init)) << f.time - kStart;
      EXPECT_EQ(s.weather_class, kCanClassNotAvailable) << f.time - kStart;
      continue;
    }
    EXPECT_EQ(s.weather_class, static_cast<int>(WeatherClass::fog)) << f.time - kStart;
    EXPECT_EQ(s.system_state, static_cast<int>(SystemState::valid)) << f.time - kStart;
    if (first_valid == 0) first_valid = f.time;
  }
  ASSERT_NE(first_valid, 0);
  // enter_frames whole revolutions of 100 ms after the partial first one.
  EXPECT_GE(first_valid - kStart, rig.config.tracker.hysteresis.enter_frames * 100000);
  EXPECT_LE(first_valid - kStart,
            (rig.config.tracker.hysteresis.enter_frames + 1) * 100000 + rig.config.can.status_cycle_us + kStep);
}

TEST(CyclicTask, TenPercentLossFromTheStartOfARecordingIsDegradedInputWithoutWeather) {
  // Issue 13, defect 2: with every frame incomplete the status stayed INIT for the whole run.
  std::vector<host::RecordedDatagram> recording;
  std::string error;
  ASSERT_TRUE(host::read_recording(test::test_data_path("einride_strongest_400pkts.bin"),
                                   host::CaptureOptions{}, &recording, &error))
      << error;
  ASSERT_EQ(recording.size(), 400U);
  std::vector<test::Packet> packets;
  std::vector<MonotonicUs> times;
  const std::uint32_t t0 = vlp16::packet_timestamp_us(recording.front().bytes.data());
  for (std::size_t i = 0; i < recording.size(); ++i) {
    if (i % 10 == 0) continue;  // every 10th packet lost, the first one included
    ASSERT_EQ(recording[i].bytes.size(), vlp16::kDataPacketSize);
    test::Packet p;
    std::copy(recording[i].bytes.begin(), recording[i].bytes.end(), p.begin());
    packets.push_back(p);
    times.push_back(kStart + (vlp16::packet_timestamp_us(p.data()) - t0));
  }
  ASSERT_LT(times.back() - kStart, 1000000);  // all within 1 s: no time-out in the run
  test::VectorSource source(&packets, &times);
  Rig rig;
  ASSERT_EQ(rig.configure(rig.config), Status::ok);
  for (MonotonicUs t = kStart; t < kStart + 1000000; t += kStep) {
    source.set_now(t);
    rig.sink.set_now(t);
    rig.task().step(t, source, rig.sink);
  }
  EXPECT_EQ(source.consumed(), packets.size());
  EXPECT_GE(rig.task().counters().frames_classified, 4U);  // classified, but no evidence
  EXPECT_EQ(rig.task().status().evidence_frames, 0U);
  MonotonicUs degraded_from = 0;
  for (const SentFrame& f : rig.status_frames()) {
    const StatusSignals s = rig.decode(f);
    EXPECT_FALSE(s.weather_valid) << f.time - kStart;
    EXPECT_EQ(s.weather_class, kCanClassNotAvailable) << f.time - kStart;
    EXPECT_EQ(s.confidence_half_percent, kCanConfidenceNotAvailable) << f.time - kStart;
    if (s.system_state == static_cast<int>(SystemState::degraded_input) && degraded_from == 0) {
      degraded_from = f.time;
    }
    if (degraded_from != 0) {
      EXPECT_EQ(s.system_state, static_cast<int>(SystemState::degraded_input)) << f.time - kStart;
    } else {
      EXPECT_EQ(s.system_state, static_cast<int>(SystemState::init)) << f.time - kStart;
    }
  }
  ASSERT_NE(degraded_from, 0) << "never DegradedInput";
  EXPECT_LE(degraded_from - times.front(), 1000000);
  // The partial first revolution is not judged: the first whole one (~200 ms) decides.
  EXPECT_LE(degraded_from - times.front(), 250000);
  EXPECT_EQ(rig.task().status().state, SystemState::degraded_input);
  EXPECT_NEAR(rig.task().status().loss_permille, 100, 15);
}

TEST(CyclicTask, MissingOrUnfitModelIsReportedAsModelMismatch) {
  {
    Rig rig;
    ASSERT_EQ(rig.configure(rig.config, /*with_model=*/false), Status::ok);
    rig.run_until(kStart + 500000);
    EXPECT_EQ(rig.decode(rig.status_frames().back()).system_state,
              static_cast<int>(SystemState::model_mismatch));
    EXPECT_EQ(rig.task().counters().frames_classified, 0U);
    EXPECT_EQ(rig.task().diagnostics().model_check, kModelCheckNoModel);
  }
  {
    Rig rig;  // trained for another ROI
    rig.model.identity.roi.x_max_mm = 15000;
    ASSERT_EQ(rig.configure(rig.config), Status::ok);
    EXPECT_EQ(rig.task().model_check(), ModelCheck::roi_mismatch);
    rig.run_until(kStart + 500000);
    EXPECT_EQ(rig.task().status().state, SystemState::model_mismatch);
  }
  {
    Rig rig;  // trained for dual returns, the sensor sends strongest: found at run time
    rig.model.identity.return_mode = vlp16::ReturnMode::dual;
    ASSERT_EQ(rig.configure(rig.config), Status::ok);
    EXPECT_EQ(rig.task().model_check(), ModelCheck::ok);
    rig.run_until(kStart + 500000);
    EXPECT_EQ(rig.task().status().state, SystemState::model_mismatch);
    EXPECT_EQ(rig.task().model_check(), ModelCheck::return_mode_mismatch);
    EXPECT_GT(rig.task().counters().model_mismatch_frames, 0U);
    EXPECT_EQ(rig.task().counters().frames_classified, 0U);
  }
}

TEST(CyclicTask, DeadlineMissesAndFaultReachTheBus) {
  Rig rig;
  ASSERT_EQ(rig.configure(rig.config), Status::ok);
  rig.task().note_deadline_miss(3);
  rig.task().note_deadline_miss();
  rig.run_until(kStart + 600000);
  DiagPage page;
  DiagnosticCounters d;
  bool seen_timing = false;
  for (const SentFrame& f : rig.frames_with_id(rig.config.can.diagnostics_id)) {
    ASSERT_TRUE(unpack_diagnostics(f.frame, rig.config.can, page, d));
    if (page == DiagPage::timing) {
      seen_timing = true;
      EXPECT_EQ(d.deadline_misses, 4U);
    }
  }
  EXPECT_TRUE(seen_timing);
  rig.task().set_fault(true);
  rig.run_until(kStart + 800000);
  EXPECT_EQ(rig.decode(rig.status_frames().back()).system_state,
            static_cast<int>(SystemState::fault));
}

// Issue 12: a scene unlike the training data (a wall at 1 m, outside the trained range of
// mean_r_echo1) goes out as NotAssessable with WeatherValid 0, never as a class; diagnostics
// page 6 names the reason and the feature; the known scene afterwards is Clear again.
TEST(CyclicTask, SceneOutsideTheTrainedRangeIsNotAssessableOnTheBus) {
  Rig rig;
  const auto f = static_cast<std::size_t>(Feature::mean_r_echo1);
  NoveltyModel& n = rig.model.tables.novelty;
  n.distance_threshold_q16 = 1000 << 16;  // the range check decides here
  n.z_min_q16.fill(-kZLimitQ16);
  n.z_max_q16.fill(kZLimitQ16);
  n.z_min_q16[f] = -(52429);  // -0.8: 2 m and nearer are outside (z = (x - 10 m) / 10 m)
  ASSERT_EQ(rig.configure(rig.config), Status::ok);
  rig.run_until(kStart + 1000000);
  ASSERT_EQ(rig.decode(rig.status_frames().back()).weather_class,
            static_cast<int>(WeatherClass::clear));
  rig.sensor.distance_raw = 500;  // 1 m: the model would call it fog, confidently
  const std::size_t wall_from = rig.status_frames().size();
  rig.run_until(kStart + 2100000);
  const std::vector<SentFrame> frames = rig.status_frames();
  bool saw_fog = false;
  for (std::size_t i = wall_from; i < frames.size(); ++i) {
    saw_fog = saw_fog || rig.decode(frames[i]).weather_class == static_cast<int>(WeatherClass::fog);
  }
  EXPECT_FALSE(saw_fog);
  const StatusSignals last = rig.decode(frames.back());
  EXPECT_EQ(last.weather_class, kCanClassNotAssessable);
  EXPECT_FALSE(last.weather_valid);
  EXPECT_EQ(last.system_state, static_cast<int>(SystemState::valid));
  EXPECT_EQ(last.confidence_half_percent, kCanConfidenceNotAvailable);
  EXPECT_EQ(last.mor_m, kCanMorNotAvailable);
  DiagPage page;
  DiagnosticCounters d;
  bool seen_novelty = false;
  for (const SentFrame& sent : rig.frames_with_id(rig.config.can.diagnostics_id)) {
    ASSERT_TRUE(unpack_diagnostics(sent.frame, rig.config.can, page, d));
    if (page == DiagPage::novelty && sent.time > kStart + 1500000) {  // pages 7 cycles apart
      seen_novelty = true;
      EXPECT_GE(d.not_assessable_frames, 5U);
      EXPECT_EQ(d.last_novelty_reason, static_cast<std::uint8_t>(NoveltyReason::feature_range));
      EXPECT_EQ(d.last_novelty_feature, f);
    }
  }
  EXPECT_TRUE(seen_novelty);
  rig.sensor.distance_raw = 7500;  // 15 m again
  rig.run_until(kStart + 3000000);
  const StatusSignals back = rig.decode(rig.status_frames().back());
  EXPECT_EQ(back.weather_class, static_cast<int>(WeatherClass::clear));
  EXPECT_TRUE(back.weather_valid);
}

TEST(CyclicTask, InvalidConfigurationIsRefusedAndAnUnconfiguredTaskDoesNothing) {
  static CyclicTask task;
  CyclicTaskConfig c;
  c.max_datagrams_per_step = 0;
  EXPECT_EQ(task.configure(c), Status::invalid_argument);
  EXPECT_FALSE(task.configured());
  SimulatedSensor sensor(kStart);
  RecordingSink sink;
  const StepReport r = task.step(kStart, sensor, sink);
  EXPECT_EQ(r.datagrams, 0);
  EXPECT_TRUE(sink.attempts.empty());
  c = {};
  c.can.status_cycle_us = 0;
  EXPECT_EQ(validate(c), Status::invalid_argument);
  c = {};
  c.tracker.quality_window_frames = 0;
  EXPECT_EQ(validate(c), Status::invalid_argument);
  std::printf("sizeof(CyclicTask) = %zu bytes (SensorPipeline %zu)\n", sizeof(CyclicTask),
              sizeof(SensorPipeline));
}


// Frame-synchronous status: the status is queued in the very step that completes a frame;
// at 600 rpm that is every 100 ms. When the sensor goes silent the timer stands in (first
// 1.5 cycles after the last frame end, then every cycle) and the change to SENSOR_TIMEOUT
// goes out in the step that detects it.
TEST(CyclicTask, FrameSynchronousStatusGoesOutInTheStepThatEndsTheFrame) {
  Rig rig;
  rig.config.send_status_at_frame_end = true;
  rig.sensor.outage_from = kStart + 2000000;  // silent after 2 s
  ASSERT_EQ(rig.configure(rig.config), Status::ok);
  std::vector<MonotonicUs> frame_end_steps;
  constexpr MonotonicUs kFineStep = 1000;  // an executive woken by every packet burst
  for (MonotonicUs t = kStart; t < kStart + 3000000; t += kFineStep) {
    rig.sensor.set_now(t);
    rig.sink.set_now(t);
    if (rig.task().step(t, rig.sensor, rig.sink).frames_completed > 0) {
      frame_end_steps.push_back(t);
    }
  }
  const auto frames = rig.status_frames();
  ASSERT_GT(frame_end_steps.size(), 15U);
  std::size_t at_frame_end = 0;
  for (const SentFrame& f : frames) {
    at_frame_end += std::count(frame_end_steps.begin(), frame_end_steps.end(), f.time) > 0;
  }
  // Every frame end after the first status is served at once (the first frame completes
  // within half a cycle of the INIT status at start-up and may be skipped).
  EXPECT_GE(at_frame_end + 1, frame_end_steps.size());
  const MonotonicUs cycle = rig.config.can.status_cycle_us;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const MonotonicUs gap = frames[i].time - frames[i - 1].time;
    EXPECT_GE(gap, cycle / 2) << i;
    EXPECT_LE(gap, cycle + cycle / 2) << i;
  }
  // Silent from 2 s: the stand-in 1.5 cycles after the last frame end, then every cycle;
  // the time-out (500 ms) goes out as soon as the tracker sees it.
  std::vector<MonotonicUs> after;
  for (const SentFrame& f : frames) {
    if (f.time > kStart + 2000000) after.push_back(f.time);
  }
  ASSERT_GE(after.size(), 5U);
  for (std::size_t i = 2; i < after.size(); ++i) {
    const StatusSignals s = rig.decode(*std::find_if(frames.begin(), frames.end(),
        [&](const SentFrame& f) { return f.time == after[i]; }));
    if (s.system_state != static_cast<int>(SystemState::sensor_timeout)) {
      EXPECT_EQ(after[i] - after[i - 1], cycle) << i;
    }
  }
  const auto first_timeout = std::find_if(frames.begin(), frames.end(), [&](const SentFrame& f) {
    return rig.decode(f).system_state == static_cast<int>(SystemState::sensor_timeout);
  });
  ASSERT_NE(first_timeout, frames.end());
  const MonotonicUs detected = rig.sensor.last_receive_time() + rig.config.tracker.sensor_timeout_us;
  EXPECT_GE(first_timeout->time, detected);
  EXPECT_LE(first_timeout->time, detected + kFineStep) << "sent in the step that detects it";
  E2eProfile1Receiver rx;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const E2eCheckStatus e2e = rx.check(status_e2e_config(rig.config.can), frames[i].frame.data.data(), 8);
    EXPECT_EQ(e2e, i == 0 ? E2eCheckStatus::initial : E2eCheckStatus::ok) << i;
  }
  EXPECT_EQ(rig.decode(frames.back()).system_state, static_cast<int>(SystemState::sensor_timeout));
}

}  // namespace
}  // namespace lidarwx
