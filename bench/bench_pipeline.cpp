// Google Benchmark: SensorPipeline::process_datagram() (decode + ROI accumulation, no point
// buffer) per packet, next to a floor that only reads every byte of the same packets.
//
//   BM_ReadFloor/<set>                   one packet per iteration: sum of its 1206 bytes
//   BM_PipelineRealRecording             the einride recording (400 packets, strongest)
//   BM_PipelineDenseDualFullRevolution   400 dense dual packets, 600 rpm, ranges 2-60 m
//   BM_PipelineDenseDualFacingRoi        400 dense dual packets, all within +-2 deg of 0
//
// A pipeline iteration is one pass over its 400-packet set, timed manually; in the same
// iteration the floor is timed over the same 400 packets (alternating which goes first),
// so the counters ns_per_packet, floor_ns_per_packet and ratio_to_floor come from one run
// under the same conditions. Before every pass but the first the set's timestamps are
// advanced (untimed), so the pipeline sees one continuous stream and frames keep rolling.
// After all benchmarks a summary table is printed (docs/performance.md).
//
// Extra option: --recording=PATH (default $LIDARWX_RECORDING or tests/data/...).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <unistd.h>

#include "bench_cases.hpp"
#include "lidarwx/cyclic_task.hpp"
#include "lidarwx/lidarwx_task.h"
#include "lidarwx/models/vlp16_strongest.hpp"
#include "lidarwx/sensor_pipeline.hpp"

namespace {

using lidarwx::SensorPipeline;
using lidarwx::bench::Case;
using lidarwx::bench::Packet;
using lidarwx::bench::PacketSet;
using Clock = std::chrono::steady_clock;

struct CaseInfo {
  Case id;
  const char* benchmark;  // pipeline benchmark name
  const char* label;      // row label of the summary
};

constexpr CaseInfo kCases[] = {
    {Case::real, "BM_PipelineRealRecording", "real recording (strongest)"},
    {Case::dense_full, "BM_PipelineDenseDualFullRevolution", "dense dual, full revolution"},
    {Case::dense_roi, "BM_PipelineDenseDualFacingRoi", "dense dual, facing the ROI"},
};

double elapsed_ns(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::nano>(b - a).count();
}

bool stream_was_clean(const lidarwx::DecodeCounters& c) {
  return c.data_packets == c.datagrams && c.timestamp_regressions == 0 &&
         c.missing_packets == 0 && c.awaiting_detection == 0 && c.unsupported_sensor == 0;
}

void BM_ReadFloor(benchmark::State& state, const PacketSet* set) {
  const std::vector<Packet>& packets = set->packets;
  std::size_t i = 0;
  for (auto _ : state) {
    std::uint32_t sum = lidarwx::bench::read_every_byte(packets[i].data(), packets[i].size());
    benchmark::DoNotOptimize(sum);
    i = i + 1 == packets.size() ? 0 : i + 1;
  }
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() *
                          static_cast<std::int64_t>(lidarwx::vlp16::kDataPacketSize));
}

void BM_Pipeline(benchmark::State& state, const PacketSet* set) {
  std::vector<Packet> packets = set->packets;
  SensorPipeline pipeline;
  if (pipeline.configure(lidarwx::bench::bench_config()) != lidarwx::Status::ok) {
    state.SkipWithError("configure failed");
    return;
  }
  double pipeline_ns = 0.0;
  double floor_ns = 0.0;
  std::uint64_t frames = 0;
  std::uint64_t passes = 0;
  for (auto _ : state) {
    if (passes > 0) {
      lidarwx::bench::restamp(packets, set->replay_shift_us);
    }
    const bool floor_first = (passes & 1U) != 0U;
    Clock::time_point f0{};
    Clock::time_point f1{};
    if (floor_first) {
      f0 = Clock::now();
      for (const Packet& p : packets) {
        std::uint32_t sum = lidarwx::bench::read_every_byte(p.data(), p.size());
        benchmark::DoNotOptimize(sum);
      }
      f1 = Clock::now();
    }
    const Clock::time_point t0 = Clock::now();
    for (const Packet& p : packets) {
      const lidarwx::DatagramOutcome outcome =
          pipeline.process_datagram(p.data(), p.size(), lidarwx::kNoHostTime);
      frames += outcome.frames_completed;
    }
    const Clock::time_point t1 = Clock::now();
    if (!floor_first) {
      f0 = Clock::now();
      for (const Packet& p : packets) {
        std::uint32_t sum = lidarwx::bench::read_every_byte(p.data(), p.size());
        benchmark::DoNotOptimize(sum);
      }
      f1 = Clock::now();
    }
    state.SetIterationTime(elapsed_ns(t0, t1) * 1e-9);
    pipeline_ns += elapsed_ns(t0, t1);
    floor_ns += elapsed_ns(f0, f1);
    passes += 1;
  }
  if (!stream_was_clean(pipeline.counters())) {
    state.SkipWithError("the pipeline rejected packets: the measurement is not valid");
    return;
  }
  const double n = static_cast<double>(passes * packets.size());
  state.counters["ns_per_packet"] = pipeline_ns / n;
  state.counters["floor_ns_per_packet"] = floor_ns / n;
  state.counters["ratio_to_floor"] = pipeline_ns / floor_ns;
  state.counters["frames"] = static_cast<double>(frames);
  state.SetItemsProcessed(static_cast<std::int64_t>(passes * packets.size()));
}

// Prints as the console reporter does and keeps every run for the summary.
class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  explicit SummaryReporter(bool color) : ConsoleReporter(color ? OO_ColorTabular : OO_Tabular) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.error_occurred) {
        continue;
      }
      // One repetition: the iteration run. Several: prefer the median aggregate. The key
      // is the registered name, without the "/manual_time" suffix.
      const std::string& name = run.run_name.function_name;
      if (run.run_type == Run::RT_Aggregate) {
        if (run.aggregate_name == "median") {
          kept_[name] = run;
          from_median_[name] = true;
        }
      } else if (!from_median_[name]) {
        kept_[name] = run;
      }
    }
  }

  bool used_median() const {
    for (const auto& entry : from_median_) {
      if (entry.second) {
        return true;
      }
    }
    return false;
  }

  const Run* find(const std::string& name) const {
    const auto it = kept_.find(name);
    return it == kept_.end() ? nullptr : &it->second;
  }

 private:
  std::map<std::string, Run> kept_;
  std::map<std::string, bool> from_median_;
};

double counter(const benchmark::BenchmarkReporter::Run& run, const char* name) {
  const auto it = run.counters.find(name);
  return it == run.counters.end() ? 0.0 : it->second.value;
}

void print_sizes() {
  std::printf("\nPer-sensor state (no point buffer): sizeof(lidarwx::SensorPipeline) = %zu bytes "
              "(goal <= %zu; C storage lidarwx_sensor_t %zu)\n",
              sizeof(lidarwx::SensorPipeline), lidarwx::kSensorPipelineBudgetBytes,
              sizeof(lidarwx_sensor_t));
  std::printf("Whole task: sizeof(lidarwx::CyclicTask) = %zu bytes (goal <= %zu; C storage "
              "lidarwx_task_t %zu); compiled strongest model %zu + %zu bytes of flash (ModelImage "
              "%zu)\n",
              sizeof(lidarwx::CyclicTask), lidarwx::kCyclicTaskBudgetBytes, sizeof(lidarwx_task_t),
              sizeof(lidarwx::models::kVlp16Strongest),
              sizeof(lidarwx::models::kVlp16StrongestNovelty), sizeof(lidarwx::ModelImage));
  std::printf("  parts: PipelineConfig %zu, RoiPrefilter %zu, RoiAccumulator %zu, "
              "SensorDetector %zu,\n         DecodeCounters %zu, FrameInfo %zu, "
              "2 x FrameResult %zu (RoiMoments %zu + FeatureVector %zu + FrameInfo)\n",
              sizeof(lidarwx::PipelineConfig), sizeof(lidarwx::RoiPrefilter),
              sizeof(lidarwx::RoiAccumulator), sizeof(lidarwx::SensorDetector),
              sizeof(lidarwx::DecodeCounters), sizeof(lidarwx::FrameInfo),
              2 * sizeof(lidarwx::FrameResult), sizeof(lidarwx::RoiMoments),
              sizeof(lidarwx::FeatureVector));
}

}  // namespace

int main(int argc, char** argv) {
  std::string recording = lidarwx::bench::default_recording_path();
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    constexpr const char* kFlag = "--recording=";
    if (std::strncmp(argv[i], kFlag, std::strlen(kFlag)) == 0) {
      recording = argv[i] + std::strlen(kFlag);
    } else {
      args.push_back(argv[i]);
    }
  }
  int bench_argc = static_cast<int>(args.size());
  benchmark::Initialize(&bench_argc, args.data());
  if (benchmark::ReportUnrecognizedArguments(bench_argc, args.data())) {
    return 1;
  }

  std::map<Case, PacketSet> sets;
  std::map<Case, lidarwx::bench::SetStats> stats;
  for (const CaseInfo& info : kCases) {
    std::string error;
    PacketSet set = lidarwx::bench::make_set(info.id, recording, &error);
    if (set.packets.size() < 2) {
      std::fprintf(stderr, "skipping %s: %s\n", info.benchmark, error.c_str());
      continue;
    }
    stats[info.id] = lidarwx::bench::describe(set);
    sets.emplace(info.id, std::move(set));
  }
  for (const CaseInfo& info : kCases) {
    const auto it = sets.find(info.id);
    if (it == sets.end()) {
      continue;
    }
    const PacketSet* set = &it->second;
    const std::string floor_name =
        std::string("BM_ReadFloor/") + lidarwx::bench::case_name(info.id);
    benchmark::RegisterBenchmark(floor_name.c_str(), BM_ReadFloor, set)
        ->Unit(benchmark::kNanosecond);
    benchmark::RegisterBenchmark(info.benchmark, BM_Pipeline, set)
        ->UseManualTime()
        ->Unit(benchmark::kMicrosecond);
  }

  SummaryReporter reporter(isatty(fileno(stdout)) != 0);
  benchmark::RunSpecifiedBenchmarks(&reporter);

  std::printf("\nSummary: decode + ROI accumulation per packet (process_datagram, no point "
              "buffer); floor = sum of all 1206 bytes of the same packets\n");
  std::printf("%-29s %8s %9s %8s %10s %9s %8s %9s %9s\n", "case", "returns", "prefilter", "in ROI",
              "ns", "floor ns", "ratio to", "ns", "BM_Read-");
  std::printf("%-29s %8s %9s %8s %10s %9s %8s %9s %9s\n", "", "/packet", "pass/pkt", "/packet",
              "/packet", "/packet", "floor", "/return", "Floor ns");
  for (const CaseInfo& info : kCases) {
    const benchmark::BenchmarkReporter::Run* run = reporter.find(info.benchmark);
    const auto st = stats.find(info.id);
    if (run == nullptr || st == stats.end()) {
      continue;
    }
    const benchmark::BenchmarkReporter::Run* floor_run =
        reporter.find(std::string("BM_ReadFloor/") + lidarwx::bench::case_name(info.id));
    const lidarwx::bench::SetStats& s = st->second;
    const double ns = counter(*run, "ns_per_packet");
    char standalone[32] = "-";
    if (floor_run != nullptr) {
      std::snprintf(standalone, sizeof standalone, "%.1f", floor_run->GetAdjustedRealTime());
    }
    std::printf("%-29s %8.1f %9.1f %8.1f %10.1f %9.1f %8.1f %9.2f %9s\n", info.label,
                s.returns_per_packet, s.prefilter_pass_per_packet, s.roi_returns_per_packet, ns,
                counter(*run, "floor_ns_per_packet"), counter(*run, "ratio_to_floor"),
                s.returns_per_packet > 0.0 ? ns / s.returns_per_packet : 0.0, standalone);
  }
  std::printf("(ns, floor ns and ratio: interleaved in the same iterations; BM_ReadFloor: the "
              "standalone floor benchmark on the same set%s)\n",
              reporter.used_median() ? "; medians over repetitions" : "");
  print_sizes();
  benchmark::Shutdown();
  return 0;
}
