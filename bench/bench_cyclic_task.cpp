// The daemon's per-cycle work without the sockets: CyclicTask::step() driven every 10 ms of
// task time over a dual-return stream arriving at 1508 packets/s (the dense_full set of
// bench_cases.hpp, restamped so it never ends), with the shipped dual model. Prints:
//   - the duration of step() (all steps, and the steps that close a frame), p50/p99/max;
//   - packet-to-CAN latency at frame end: task time from the receipt of the packet that
//     closes a frame to the hand-over of the first status frame carrying it to the sink
//     (the wait for the 100 ms status slot dominates; the compute part is the step time),
//     plus the wall time of that hand-over step.
// Usage: lidarwx_bench_cyclic_task [SECONDS_OF_STREAM [CASE [frame_sync]]]   (default 60
// dense_full; dense_roi: every return in the ROI, the worst case per packet, frames never
// cut; frame_sync: the status goes out at frame end and step() runs at every packet, as
// lidarwxd does when the socket wakes it, so the latency is the hand-over step itself)
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "bench_cases.hpp"
#include "lidarwx/cyclic_task.hpp"
#include "lidarwx/models/vlp16_dual.hpp"

namespace {

using namespace lidarwx;

std::int64_t wall_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

class MemorySource final : public PacketSource {
 public:
  MemorySource(const std::vector<bench::Packet>& p, std::int64_t period_ns)
      : packets_(p), period_ns_(period_ns) {}
  void advance_to(MonotonicUs now) { now_ = now; }
  bool poll(std::uint8_t* buffer, std::size_t capacity, std::size_t& size,
            MonotonicUs& receive_time_us) override {
    const MonotonicUs t = static_cast<MonotonicUs>(next_) * period_ns_ / 1000;  // us
    if (next_ >= packets_.size() || t > now_ || capacity < vlp16::kDataPacketSize) {
      return false;
    }
    std::memcpy(buffer, packets_[next_].data(), vlp16::kDataPacketSize);
    size = vlp16::kDataPacketSize;
    receive_time_us = t;
    last_receive_us_ = t;
    ++next_;
    return true;
  }
  MonotonicUs last_receive_us() const { return last_receive_us_; }

 private:
  const std::vector<bench::Packet>& packets_;
  std::int64_t period_ns_;  // packet period
  std::size_t next_ = 0;
  MonotonicUs now_ = 0;
  MonotonicUs last_receive_us_ = 0;
};

class CountingSink final : public CanSink {
 public:
  CanSendResult send(const CanFrame& frame) override {
    if (frame.id == 0x5A0U) {
      ++status_sent;
    }
    return CanSendResult::queued;
  }
  std::uint32_t status_sent = 0;
};

struct Stats {
  double p50, p99, max;
};
Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  if (v.empty()) return {0, 0, 0};
  return {v[v.size() / 2], v[std::min(v.size() - 1, v.size() * 99 / 100)], v.back()};
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 60.0;
  std::string error;
  bench::Case which = bench::Case::dense_full;
  if (argc > 2 && (!bench::parse_case(argv[2], &which) || which == bench::Case::real)) {
    std::fprintf(stderr, "bench: case must be dense_full or dense_roi (dual return)\n");
    return 2;
  }
  const bool frame_sync = argc > 3 && std::strcmp(argv[3], "frame_sync") == 0;
  const bench::PacketSet set = bench::make_set(which, "", &error);
  if (set.packets.empty()) {
    std::fprintf(stderr, "bench: %s\n", error.c_str());
    return 1;
  }
  const std::int64_t period_ns = 663130;  // 1508 packets/s
  const std::size_t count = static_cast<std::size_t>(seconds * 1e9 / period_ns);
  const std::vector<bench::Packet> packets = bench::make_sequence(set, count);
  MemorySource source(packets, period_ns);
  CountingSink sink;
  static CyclicTask task;
  CyclicTaskConfig config;
  config.pipeline.roi = models::kVlp16Dual.identity.roi;
  config.max_datagrams_per_step = 112;  // as lidarwxd with --step-ms 10
  config.send_status_at_frame_end = frame_sync;
  // Woken by every packet (frame_sync) or by a 10 ms timer.
  const MonotonicUs step_period = frame_sync ? period_ns / 1000 : 10000;
  if (task.configure(config, &models::kVlp16Dual) != Status::ok) {
    std::fprintf(stderr, "bench: configure failed\n");
    return 1;
  }
  std::vector<double> step_us, frame_step_us, latency_ms, handover_step_us;
  bool waiting = false;
  MonotonicUs frame_end_receive = 0;
  const MonotonicUs end_us = static_cast<MonotonicUs>(seconds * 1e6);
  for (MonotonicUs now = step_period; now <= end_us; now += step_period) {
    source.advance_to(now);
    const std::uint32_t sent_before = sink.status_sent;
    const std::int64_t t0 = wall_ns();
    const StepReport r = task.step(now, source, sink);
    const double us = static_cast<double>(wall_ns() - t0) / 1000.0;
    step_us.push_back(us);
    if (r.frames_classified > 0) {
      frame_step_us.push_back(us);
      if (!waiting) {
        waiting = true;
        frame_end_receive = source.last_receive_us();  // upper bound of the closing packet
      }
    }
    if (waiting && sink.status_sent > sent_before) {
      latency_ms.push_back(static_cast<double>(now - frame_end_receive) / 1000.0);
      handover_step_us.push_back(us);
      waiting = false;
    }
  }
  const TaskCounters& c = task.counters();
  std::printf("CyclicTask::step, %s, dual return 1508 packets/s, %s, %.0f s of "
              "stream, %u frames, %u classified, %u status frames\n",
              bench::case_name(which),
              frame_sync ? "step at every packet, status at frame end" : "step 10 ms, status on the 100 ms grid",
              seconds, c.frames, c.frames_classified, c.status_frames_sent);
  const Stats a = stats(step_us), f = stats(frame_step_us), l = stats(latency_ms),
              h = stats(handover_step_us);
  std::printf("  step duration, all %zu steps:         p50 %7.1f us  p99 %7.1f us  max %7.1f us\n",
              step_us.size(), a.p50, a.p99, a.max);
  std::printf("  step duration, %zu frame-closing steps: p50 %7.1f us  p99 %7.1f us  max %7.1f us\n",
              frame_step_us.size(), f.p50, f.p99, f.max);
  std::printf("  packet-to-CAN latency at frame end (task time): "
              "p50 %.1f ms  p99 %.1f ms  max %.1f ms (%zu frames)\n",
              l.p50, l.p99, l.max, latency_ms.size());
  std::printf("  ... compute part (the step handing the frame over): p50 %.1f us  p99 %.1f us  "
              "max %.1f us\n", h.p50, h.p99, h.max);
  const DecodeCounters& d = task.decode_counters();
  std::printf("  decode: %u datagrams, %u data packets, %u missing, %u incomplete frames, "
              "%u timestamp regressions\n",
              d.datagrams, d.data_packets, d.missing_packets, d.incomplete_frames,
              d.timestamp_regressions);
  return (c.frames_classified > 0 || which == bench::Case::dense_roi) && d.data_packets + 1000 >= d.datagrams ? 0 : 1;
}
