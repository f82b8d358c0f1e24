// Zero heap allocations across packet decode, ROI accumulation, feature computation,
// fixed-point classification and the cyclic task's step (status tracking, CAN frames).
// operator new/delete and malloc/calloc/realloc are replaced for this binary (built
// without sanitizers); the counter is armed only around the code under test.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>
#include <vector>

#include "lidarwx/cyclic_task.hpp"
#include "lidarwx/sensor_pipeline.hpp"
#include "lidarwx/weather_model.hpp"
#include "support/cyclic_fakes.hpp"
#include "support/packet_builder.hpp"

extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void __libc_free(void*);

namespace {
bool g_armed = false;
std::size_t g_allocations = 0;
void note() {
  if (g_armed) {
    ++g_allocations;
  }
}
}  // namespace

extern "C" void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t m) {
  note();
  return __libc_calloc(n, m);
}
extern "C" void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
extern "C" void free(void* p) { __libc_free(p); }

void* operator new(std::size_t n) {
  note();
  void* p = __libc_malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note();
  return __libc_malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }

namespace lidarwx {
namespace {

class Armed {
 public:
  Armed() {
    g_allocations = 0;
    g_armed = true;
  }
  ~Armed() { g_armed = false; }
  std::size_t count() const { return g_allocations; }
};

TEST(NoAllocation, TheCounterSeesAnAllocation) {
  // Proves the test below can fail: an allocation on the armed path is counted.
  std::size_t seen = 0;
  {
    Armed armed;
    int* p = new int(5);
    void* q = std::malloc(16);
    seen = armed.count();
    std::free(q);
    delete p;
  }
  EXPECT_EQ(seen, 2U);
}

void run_without_allocation(vlp16::ReturnMode mode, DualCounting counting) {
  test::StreamSpec spec;
  spec.mode = mode;
  // Prepared before arming: a few revolutions of a varied scene.
  const auto packets = test::make_stream(
      spec, 2000, [mode](test::Packet& p, std::size_t g, std::uint16_t az) {
        for (std::size_t k = 0; k < vlp16::kRecordsPerBlock; ++k) {
          const auto d = static_cast<std::uint16_t>(800 + (az * 7 + k * 131) % 9000);
          if (mode == vlp16::ReturnMode::dual) {
            vlp16::set_dual_pair(p.data(), g, k, {d, 60}, {static_cast<std::uint16_t>(d + 500), 9});
          } else {
            vlp16::set_single_return(p.data(), g, k, {d, 60});
          }
        }
      });
  static SensorPipeline pipeline;
  static PointBuffer<vlp16::kMaxReturnsPerPacket> points;
  // A small hand-made model, so classification runs on every completed frame too.
  LinearWeatherModel model{};
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    model.scaling[f].exponent = 8;
    model.scaling[f].scale_q = 1 << 8;
    model.classes[f % kClassCount].weight_q16[f] = 1 << 14;
  }
  model.calibration_q16 = {94548, 94548, 94548};  // log2(e), T = 1
  std::uint32_t decisions = 0;
  PipelineConfig config;
  config.dual_counting = counting;
  std::uint32_t frames = 0;
  std::size_t allocations = 0;
  {
    Armed armed;
    if (pipeline.configure(config) != Status::ok) {
      ADD_FAILURE() << "configure failed";
    }
    for (std::size_t i = 0; i < packets.size(); ++i) {
      points.clear();
      // Every other packet also through the point-collecting path.
      const DatagramOutcome o = pipeline.process_datagram(
          packets[i].data(), packets[i].size(), 1700000000000000LL, i % 2 == 0 ? &points : nullptr);
      frames += o.frames_completed;
      for (std::uint8_t k = 0; k < o.frames_completed; ++k) {
        QuantizedFeatures q;
        quantize_features(pipeline.completed_frame(k).features, model, q, nullptr);
        decisions += classify(q, model).confidence_q16 > 0U ? 1U : 0U;
      }
    }
    frames += pipeline.flush();
    allocations = armed.count();
  }
  EXPECT_EQ(allocations, 0U);
  EXPECT_GE(frames, 10U);  // many frames were really completed, features computed
  EXPECT_GE(decisions, frames - 1U);  // and classified (the flushed frame is not)
}

TEST(NoAllocation, StrongestStreamDecodeAccumulateAndFeatures) {
  run_without_allocation(vlp16::ReturnMode::strongest, DualCounting::paper);
}

TEST(NoAllocation, DualStreamDecodeAccumulateAndFeaturesBothCountings) {
  run_without_allocation(vlp16::ReturnMode::dual, DualCounting::paper);
  run_without_allocation(vlp16::ReturnMode::dual, DualCounting::distinct);
}

TEST(NoAllocation, CyclicTaskStepInSteadyState) {
  // Prepared before arming: 2.9 s of a 600 rpm stream (754 packets/s) with receive times.
  constexpr MonotonicUs kStart = 1000000;
  const auto packets = test::make_stream(test::StreamSpec{}, 2200,
                                         test::uniform_filler(vlp16::ReturnMode::strongest,
                                                              {7500, 60}, {7550, 20}));
  std::vector<MonotonicUs> times;
  for (std::size_t i = 0; i < packets.size(); ++i) {
    times.push_back(test::packet_receive_time(kStart, i));
  }
  test::VectorSource source(&packets, &times);
  test::CountingSink sink;
  static CyclicTask task;
  const ModelImage model = test::one_feature_model();
  ASSERT_EQ(task.configure(CyclicTaskConfig{}, &model), Status::ok);
  std::size_t allocations = 0;
  {
    Armed armed;
    for (MonotonicUs now = kStart; now < kStart + 3000000; now += 10000) {
      source.set_now(now);
      (void)task.step(now, source, sink);
    }
    allocations = armed.count();
  }
  EXPECT_EQ(allocations, 0U);
  EXPECT_EQ(source.consumed(), packets.size());
  EXPECT_GE(task.counters().frames_classified, 25U);
  EXPECT_EQ(task.status().state, SystemState::valid);
  EXPECT_EQ(sink.frames, 90U);  // 30 status + 30 quantities + 30 diagnostics frames
}

}  // namespace
}  // namespace lidarwx
