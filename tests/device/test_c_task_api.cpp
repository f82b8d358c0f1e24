// The C task API (lidarwx_task.h) against the C++ CyclicTask it wraps: the same stream and
// the same step times give the same CAN frames, byte for byte, whether datagrams are fed
// or polled through the C callbacks; contracts on bad calls; the shipped model handles.
#include "lidarwx/lidarwx_task.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "lidarwx/cyclic_task.hpp"
#include "lidarwx/models/vlp16_dual.hpp"
#include "lidarwx/models/vlp16_strongest.hpp"
#include "c_shim_internal.hpp"  // the model handle, to wrap the test model
#include "support/cyclic_fakes.hpp"

namespace lidarwx {
namespace {

constexpr MonotonicUs kStart = 2000000;
constexpr MonotonicUs kStep = 10000;

// The one-feature test model (clear beyond 10 m) behind a C handle, as the shipped ones.
const ModelImage& test_model_image() {
  static const ModelImage image = test::one_feature_model();
  return image;
}
const lidarwx_model_t* test_model() {
  static const CompiledModel compiled = compiled_view(test_model_image());
  static const lidarwx_model handle{&compiled};
  return &handle;
}

struct Stream {
  std::vector<test::Packet> packets;
  std::vector<MonotonicUs> times;
};

// ~3 s of a 600 rpm strongest-return stream; returns at 15 m (7500 x 2 mm).
Stream make_stream(std::uint16_t distance_raw) {
  Stream s;
  s.packets = test::make_stream(test::StreamSpec{}, 2300,
                                test::uniform_filler(vlp16::ReturnMode::strongest,
                                                     {distance_raw, 60}, {distance_raw, 20}));
  for (std::size_t i = 0; i < s.packets.size(); ++i) {
    s.times.push_back(test::packet_receive_time(kStart, i));
  }
  return s;
}

struct CFrames {
  std::vector<lidarwx_can_frame_t> frames;
  std::vector<int> script;  ///< answers consumed from the front, then QUEUED
  std::size_t pos = 0;
};

int record(void* context, const lidarwx_can_frame_t* frame) {
  auto* out = static_cast<CFrames*>(context);
  const int answer = out->pos < out->script.size() ? out->script[out->pos++] : LIDARWX_CAN_QUEUED;
  if (answer == LIDARWX_CAN_QUEUED) {
    out->frames.push_back(*frame);
  }
  return answer;
}

struct CPoll {
  const Stream* stream;
  std::size_t next = 0;
  MonotonicUs now = 0;
};

int poll_stream(void* context, std::uint8_t* buffer, std::size_t capacity, std::size_t* size,
                std::int64_t* received_us) {
  auto* p = static_cast<CPoll*>(context);
  if (p->next >= p->stream->packets.size() || p->stream->times[p->next] > p->now ||
      capacity < vlp16::kDataPacketSize) {
    return 0;
  }
  std::memcpy(buffer, p->stream->packets[p->next].data(), vlp16::kDataPacketSize);
  *size = vlp16::kDataPacketSize;
  *received_us = p->stream->times[p->next];
  ++p->next;
  return 1;
}

// Steps the C task every kStep until `until`, the task polling the stream itself.
void run_polled(lidarwx_task_t* task, const Stream& s, MonotonicUs until, CFrames* c) {
  CPoll poll{&s};
  for (MonotonicUs now = kStart; now < until; now += kStep) {
    poll.now = now;
    ASSERT_EQ(lidarwx_task_step(task, now, poll_stream, &poll, record, c, nullptr), LIDARWX_OK);
  }
}

bool same(const CanFrame& a, const lidarwx_can_frame_t& b) {
  return a.id == b.id && a.extended == (b.extended != 0U) && a.dlc == b.dlc &&
         std::memcmp(a.data.data(), b.data, 8) == 0;
}

// The C++ task polled from a VectorSource: the reference.
std::vector<CanFrame> reference_frames(const Stream& s, const ModelImage* model,
                                       MonotonicUs until) {
  static CyclicTask task;
  CyclicTaskConfig config;
  if (model != nullptr) {
    config.pipeline.roi = model->identity.roi;
    config.pipeline.dual_counting = model->identity.dual_counting;
  }
  EXPECT_EQ(task.configure(config, model), Status::ok);
  test::VectorSource source(&s.packets, &s.times);
  test::RecordingSink sink;
  for (MonotonicUs now = kStart; now < until; now += kStep) {
    source.set_now(now);
    task.step(now, source, sink);
  }
  std::vector<CanFrame> out;
  for (const test::SentFrame& f : sink.queued) {
    out.push_back(f.frame);
  }
  return out;
}

// A compiled-in model: the reference runs its expanded ModelImage (every table as in the
// model file), so the C task with the packed tables is checked against the full ones.
std::vector<CanFrame> reference_frames(const Stream& s, const CompiledModel* model,
                                       MonotonicUs until) {
  static ModelImage image;
  expand_model(*model, &image);
  return reference_frames(s, &image, until);
}

void expect_same_frames(const std::vector<CanFrame>& reference, const CFrames& c) {
  ASSERT_EQ(reference.size(), c.frames.size());
  ASSERT_GT(reference.size(), 60U);  // status, quantities and diagnostics over 3 s
  for (std::size_t i = 0; i < reference.size(); ++i) {
    EXPECT_TRUE(same(reference[i], c.frames[i])) << "frame " << i;
  }
}

TEST(CTaskApi, FedDatagramsGiveTheCyclicTasksFramesByteForByte) {
  const Stream s = make_stream(7500);
  const MonotonicUs until = kStart + 3000000;
  const std::vector<CanFrame> reference = reference_frames(s, &test_model_image(), until);
  static lidarwx_task_t task;
  ASSERT_EQ(lidarwx_task_init(&task, nullptr, test_model()), LIDARWX_OK);
  CFrames c;
  std::size_t next = 0;
  std::uint32_t fed = 0;
  for (MonotonicUs now = kStart; now < until; now += kStep) {
    while (next < s.packets.size() && s.times[next] <= now) {
      ASSERT_EQ(lidarwx_task_feed(&task, s.packets[next].data(), vlp16::kDataPacketSize,
                                  s.times[next]),
                LIDARWX_OK);
      ++next;
      ++fed;
    }
    lidarwx_step_report_t report;
    ASSERT_EQ(lidarwx_task_step(&task, now, nullptr, nullptr, record, &c, &report), LIDARWX_OK);
    EXPECT_EQ(report.datagram_budget_exhausted, 0U);
  }
  expect_same_frames(reference, c);
  lidarwx_counters_t decode;
  lidarwx_task_counters_t counters;
  ASSERT_EQ(lidarwx_task_read_counters(&task, &decode, &counters), LIDARWX_OK);
  EXPECT_EQ(decode.datagrams, fed);
  EXPECT_EQ(decode.data_packets, fed);
  EXPECT_EQ(counters.datagrams, fed);
  EXPECT_GT(counters.frames_classified, 20U);
  EXPECT_EQ(counters.steps, 300U);
}

TEST(CTaskApi, PolledDatagramsGiveTheSameFramesAndTheStatusMatchesTheBus) {
  const Stream s = make_stream(7500);
  const MonotonicUs until = kStart + 3000000;
  const std::vector<CanFrame> reference = reference_frames(s, &test_model_image(), until);
  static lidarwx_task_t task;
  ASSERT_EQ(lidarwx_task_init(&task, nullptr, test_model()), LIDARWX_OK);
  CFrames c;
  run_polled(&task, s, until, &c);
  expect_same_frames(reference, c);
  lidarwx_weather_status_t status;
  ASSERT_EQ(lidarwx_task_status(&task, &status), LIDARWX_OK);
  EXPECT_EQ(status.state, LIDARWX_STATE_VALID);
  EXPECT_EQ(status.valid, 1U);
  EXPECT_EQ(status.weather, LIDARWX_WEATHER_CLEAR);  // 15 m: clear for the test model
  EXPECT_GT(status.confidence_q16, 32768U);
}

TEST(CTaskApi, ShippedModelsRunAsInTheCppTask) {
  EXPECT_NE(lidarwx_model_vlp16_strongest(), nullptr);
  EXPECT_NE(lidarwx_model_vlp16_dual(), lidarwx_model_vlp16_strongest());
  const Stream s = make_stream(5000);
  const MonotonicUs until = kStart + 3000000;
  const std::vector<CanFrame> reference = reference_frames(s, &models::kVlp16Strongest, until);
  static lidarwx_task_t task;
  ASSERT_EQ(lidarwx_task_init(&task, nullptr, lidarwx_model_vlp16_strongest()), LIDARWX_OK);
  CFrames c;
  run_polled(&task, s, until, &c);
  expect_same_frames(reference, c);
  lidarwx_task_counters_t counters;
  ASSERT_EQ(lidarwx_task_read_counters(&task, nullptr, &counters), LIDARWX_OK);
  EXPECT_GT(counters.frames_classified, 20U);  // the shipped model fits the stream
  EXPECT_EQ(counters.model_mismatch_frames, 0U);
  // The dual model on a strongest-return stream: mismatch, never a class.
  ASSERT_EQ(lidarwx_task_init(&task, nullptr, lidarwx_model_vlp16_dual()), LIDARWX_OK);
  run_polled(&task, s, kStart + 500000, &c);
  lidarwx_weather_status_t status;
  ASSERT_EQ(lidarwx_task_status(&task, &status), LIDARWX_OK);
  EXPECT_EQ(status.state, LIDARWX_STATE_MODEL_MISMATCH);
  EXPECT_EQ(status.valid, 0U);
}

TEST(CTaskApi, BusyFramesAreOfferedAgainAndFailedOnesCounted) {
  static lidarwx_task_t task;
  ASSERT_EQ(lidarwx_task_init(&task, nullptr, nullptr), LIDARWX_OK);
  CFrames c;
  c.script = {LIDARWX_CAN_BUSY, LIDARWX_CAN_QUEUED, 7 /* not an answer: failed */};
  lidarwx_step_report_t report;
  ASSERT_EQ(lidarwx_task_step(&task, kStart, nullptr, nullptr, record, &c, &report), LIDARWX_OK);
  EXPECT_EQ(report.send_busy, 1U);
  EXPECT_EQ(report.frames_sent, 0U);  // the frames after a busy one wait
  ASSERT_EQ(lidarwx_task_step(&task, kStart + kStep, nullptr, nullptr, record, &c, &report),
            LIDARWX_OK);
  EXPECT_EQ(report.send_failed, 1U);
  lidarwx_task_counters_t counters;
  ASSERT_EQ(lidarwx_task_read_counters(&task, nullptr, &counters), LIDARWX_OK);
  EXPECT_EQ(counters.send_busy, 1U);
  EXPECT_EQ(counters.send_failed, 1U);
  lidarwx_weather_status_t status;
  ASSERT_EQ(lidarwx_task_status(&task, &status), LIDARWX_OK);
  EXPECT_EQ(status.state, LIDARWX_STATE_MODEL_MISMATCH);  // no model
}

TEST(CTaskApi, BadCallsAreRefusedAndMalformedDatagramsCounted) {
  static lidarwx_task_t task;
  std::memset(&task, 0, sizeof task);
  CFrames c;
  const std::uint8_t byte = 0;
  EXPECT_EQ(lidarwx_task_init(nullptr, nullptr, nullptr), LIDARWX_INVALID_ARGUMENT);
  EXPECT_EQ(lidarwx_task_feed(&task, &byte, 1, kStart), LIDARWX_INVALID_ARGUMENT);
  EXPECT_EQ(lidarwx_task_step(&task, kStart, nullptr, nullptr, record, &c, nullptr),
            LIDARWX_INVALID_ARGUMENT);
  lidarwx_task_config_t config;
  lidarwx_task_config_default(&config);
  config.status_cycle_us = 0;  // out of range
  EXPECT_EQ(lidarwx_task_init(&task, &config, nullptr), LIDARWX_INVALID_ARGUMENT);
  EXPECT_EQ(lidarwx_task_feed(&task, &byte, 1, kStart), LIDARWX_INVALID_ARGUMENT);
  config.status_cycle_us = 50000;
  config.status_can_id = 0x123;
  ASSERT_EQ(lidarwx_task_init(&task, &config, nullptr), LIDARWX_OK);
  EXPECT_EQ(lidarwx_task_step(&task, kStart, nullptr, nullptr, nullptr, nullptr, nullptr),
            LIDARWX_INVALID_ARGUMENT);  // no send callback
  EXPECT_EQ(lidarwx_task_feed(&task, &byte, 1, kStart), LIDARWX_OK);
  EXPECT_EQ(lidarwx_task_feed(&task, nullptr, 1206, kStart), LIDARWX_OK);
  lidarwx_step_report_t report;
  ASSERT_EQ(lidarwx_task_step(&task, kStart, nullptr, nullptr, record, &c, &report), LIDARWX_OK);
  EXPECT_EQ(report.datagrams, 2U);
  lidarwx_counters_t decode;
  ASSERT_EQ(lidarwx_task_read_counters(&task, &decode, nullptr), LIDARWX_OK);
  EXPECT_EQ(decode.datagrams, 2U);
  EXPECT_EQ(decode.wrong_size, 2U);
  EXPECT_EQ(decode.data_packets, 0U);
  ASSERT_FALSE(c.frames.empty());
  EXPECT_EQ(c.frames.front().id, 0x123U);  // the configured status identifier
  EXPECT_LE(sizeof(CyclicTask), std::size_t{LIDARWX_TASK_STORAGE_SIZE});
  EXPECT_GE(lidarwx_task_required_size(), sizeof(CyclicTask));  // plus the C observer
  EXPECT_LE(lidarwx_task_required_size(), std::size_t{LIDARWX_TASK_STORAGE_SIZE});
}

struct Observed {
  std::vector<lidarwx_frame_result_t> frames;
};

void observe(void* context, const lidarwx_frame_result_t* frame) {
  static_cast<Observed*>(context)->frames.push_back(*frame);
}

// The C++ task's own observer: what the C observer must repeat field by field.
struct CppObserved {
  std::vector<FrameResult> frames;
  std::vector<QuantizedFeatures> quantized;
  std::vector<WeatherDecision> decisions;
};

void observe_cpp(void* context, const FrameResult& frame, const QuantizedFeatures* quantized,
                 const WeatherDecision* decision) {
  auto* out = static_cast<CppObserved*>(context);
  out->frames.push_back(frame);
  ASSERT_NE(quantized, nullptr);
  ASSERT_NE(decision, nullptr);
  out->quantized.push_back(*quantized);
  out->decisions.push_back(*decision);
}

TEST(CTaskApi, FrameObserverSeesEveryFrameWithItsFeaturesAndDecision) {
  const Stream s = make_stream(5000);
  const MonotonicUs until = kStart + 1500000;
  static CyclicTask reference;
  CyclicTaskConfig config;
  config.pipeline.roi = models::kVlp16Strongest.identity.roi;
  config.pipeline.dual_counting = models::kVlp16Strongest.identity.dual_counting;
  ASSERT_EQ(reference.configure(config, &models::kVlp16Strongest), Status::ok);
  CppObserved cpp;
  reference.set_frame_observer(observe_cpp, &cpp);
  test::VectorSource source(&s.packets, &s.times);
  test::RecordingSink sink;
  static lidarwx_task_t task;
  ASSERT_EQ(lidarwx_task_init(&task, nullptr, lidarwx_model_vlp16_strongest()), LIDARWX_OK);
  Observed c;
  ASSERT_EQ(lidarwx_task_set_frame_observer(&task, observe, &c), LIDARWX_OK);
  CFrames sent;
  run_polled(&task, s, until, &sent);
  for (MonotonicUs now = kStart; now < until; now += kStep) {
    source.set_now(now);
    reference.step(now, source, sink);
  }
  lidarwx_task_counters_t counters;
  ASSERT_EQ(lidarwx_task_read_counters(&task, nullptr, &counters), LIDARWX_OK);
  ASSERT_GT(c.frames.size(), 10U);
  EXPECT_EQ(c.frames.size(), counters.frames);
  ASSERT_EQ(c.frames.size(), cpp.frames.size());
  for (std::size_t i = 0; i < c.frames.size(); ++i) {
    const lidarwx_frame_result_t& f = c.frames[i];
    const WeatherDecision& d = cpp.decisions[i];
    EXPECT_EQ(f.index, cpp.frames[i].info.index);
    EXPECT_EQ(f.end_time_us, cpp.frames[i].info.end_time_us);
    EXPECT_EQ(f.packets, cpp.frames[i].info.packets);
    EXPECT_EQ(f.complete, cpp.frames[i].info.complete ? 1U : 0U);
    EXPECT_EQ(f.classified, 1U);
    EXPECT_EQ(f.feature_valid_mask, cpp.frames[i].features.valid_mask);
    EXPECT_EQ(std::memcmp(f.feature, cpp.frames[i].features.value.data(), sizeof f.feature), 0);
    EXPECT_EQ(std::memcmp(f.feature_q, cpp.quantized[i].x_q.data(), sizeof f.feature_q), 0);
    EXPECT_EQ(f.weather, static_cast<std::uint8_t>(d.cls));
    EXPECT_EQ(f.assessable, d.novelty.assessable ? 1U : 0U);
    EXPECT_EQ(f.novelty_distance_q16, d.novelty.distance_q16);
    EXPECT_EQ(f.confidence_q16, d.confidence_q16);
    for (std::size_t k = 0; k < kClassCount; ++k) {
      EXPECT_EQ(f.score_q32[k], d.score[k]);
      EXPECT_EQ(f.probability_q16[k], d.probability_q16[k]);
    }
    EXPECT_EQ(f.mor_m, d.mor_m);
    EXPECT_EQ(f.rain_rate_q8, d.rain_rate_q8);
  }
  // Removed: no more calls; re-init removes it too.
  ASSERT_EQ(lidarwx_task_set_frame_observer(&task, nullptr, nullptr), LIDARWX_OK);
  const std::size_t seen = c.frames.size();
  run_polled(&task, s, until + 300000, &sent);
  EXPECT_EQ(c.frames.size(), seen);
  ASSERT_EQ(lidarwx_task_set_frame_observer(&task, observe, &c), LIDARWX_OK);
  ASSERT_EQ(lidarwx_task_init(&task, nullptr, lidarwx_model_vlp16_strongest()), LIDARWX_OK);
  run_polled(&task, s, until, &sent);
  EXPECT_EQ(c.frames.size(), seen);
  // The dual model on a strongest stream: frames observed, none classified.
  ASSERT_EQ(lidarwx_task_init(&task, nullptr, lidarwx_model_vlp16_dual()), LIDARWX_OK);
  ASSERT_EQ(lidarwx_task_set_frame_observer(&task, observe, &c), LIDARWX_OK);
  run_polled(&task, s, kStart + 500000, &sent);
  ASSERT_GT(c.frames.size(), seen);
  EXPECT_EQ(c.frames.back().classified, 0U);
  EXPECT_EQ(c.frames.back().score_q32[0], 0);
  lidarwx_task_t uninitialised{};
  EXPECT_EQ(lidarwx_task_set_frame_observer(&uninitialised, observe, &c),
            LIDARWX_INVALID_ARGUMENT);
  EXPECT_EQ(lidarwx_task_set_frame_observer(nullptr, observe, &c), LIDARWX_INVALID_ARGUMENT);
}

}  // namespace
}  // namespace lidarwx
