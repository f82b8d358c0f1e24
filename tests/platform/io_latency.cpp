// Measures the platform path of the cyclic task: a thread sends VLP-16-sized datagrams on
// loopback at the sensor's rate, the CyclicExecutive wakes on the UDP socket, the callback
// drains the UdpPacketSource and hands one CAN frame per datagram to a sink. Prints the
// percentiles of send -> callback and send -> CAN frame queued.
// Usage: io_latency [--packets N] [--period-us P] [--fifo PRIO] [--can IFACE]
//   without --can the frames go to a sink that only counts them.
// Statically linked, so it also runs in the VM (tools/scripts/vm/run-vcan-test.sh).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "lidarwx/linux/clock.hpp"
#include "lidarwx/linux/cyclic_executive.hpp"
#include "lidarwx/linux/socketcan_sink.hpp"
#include "lidarwx/linux/udp_packet_source.hpp"
#include "platform/udp_test_util.hpp"

namespace {
class CountingSink final : public lidarwx::CanSink {
 public:
  lidarwx::CanSendResult send(const lidarwx::CanFrame&) override {
    ++count;
    return lidarwx::CanSendResult::queued;
  }
  unsigned count = 0;
};

void print(const char* what, std::vector<std::int64_t> v) {
  if (v.empty()) {
    std::printf("%s: no samples\n", what);
    return;
  }
  std::sort(v.begin(), v.end());
  auto at = [&v](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]; };
  std::printf("%-26s n %zu  p50 %5lld us  p90 %5lld us  p99 %5lld us  max %6lld us\n", what,
              v.size(), static_cast<long long>(at(0.5)), static_cast<long long>(at(0.9)),
              static_cast<long long>(at(0.99)), static_cast<long long>(v.back()));
}
}  // namespace

int main(int argc, char** argv) {
  int packets = 3000;
  std::int64_t period_us = 10000;
  int fifo = 0;
  std::string can;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--packets") packets = std::atoi(argv[i + 1]);
    else if (a == "--period-us") period_us = std::atoll(argv[i + 1]);
    else if (a == "--fifo") fifo = std::atoi(argv[i + 1]);
    else if (a == "--can") can = argv[i + 1];
    else { std::fprintf(stderr, "unknown option %s\n", a.c_str()); return 2; }
  }
  std::string error;
  lidarwx::host::ExecutiveConfig ec;
  ec.period_us = period_us;
  ec.fifo_priority = fifo;
  ec.lock_memory = fifo > 0;
  auto executive = lidarwx::host::CyclicExecutive::create(ec, &error);
  if (!executive) { std::fprintf(stderr, "%s\n", error.c_str()); return 1; }
  for (const auto& w : executive->warnings()) std::printf("warning: %s\n", w.c_str());
  lidarwx::host::UdpSourceConfig uc;
  uc.bind_address = "127.0.0.1";
  uc.port = 0;
  auto source = lidarwx::host::UdpPacketSource::open(uc, &error);
  if (!source || !executive->watch(source->fd(), &error)) { std::fprintf(stderr, "%s\n", error.c_str()); return 1; }
  CountingSink counting;
  std::unique_ptr<lidarwx::host::SocketCanSink> socketcan;
  lidarwx::CanSink* sink = &counting;
  if (!can.empty()) {
    lidarwx::host::SocketCanConfig cc;
    cc.interface = can;
    socketcan = lidarwx::host::SocketCanSink::open(cc, &error);
    if (!socketcan) { std::fprintf(stderr, "%s\n", error.c_str()); return 1; }
    sink = socketcan.get();
  }
  std::thread sender([port = source->port(), packets]() {
    lidarwx::test::UdpSender s;
    const std::int64_t start = lidarwx::host::monotonic_now_us() + 10000;
    std::vector<std::uint8_t> bytes(1206);
    for (int i = 0; i < packets; ++i) {
      const timespec at = lidarwx::host::from_us(start + i * 1327);  // 754 packets/s
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr);
      const std::int64_t t = lidarwx::host::monotonic_now_us();
      std::memcpy(bytes.data(), &t, sizeof t);
      s.send("127.0.0.1", port, bytes);
    }
  });
  std::vector<std::int64_t> to_callback, to_queued;
  to_callback.reserve(static_cast<std::size_t>(packets));
  to_queued.reserve(static_cast<std::size_t>(packets));
  std::uint8_t buffer[1500];
  unsigned busy = 0;
  const bool ok = executive->run(
      [&](lidarwx::MonotonicUs now) {
        std::size_t size = 0;
        lidarwx::MonotonicUs received = 0;
        while (source->poll(buffer, sizeof buffer, size, received)) {
          std::int64_t sent = 0;
          std::memcpy(&sent, buffer, sizeof sent);
          to_callback.push_back(now - sent);
          lidarwx::CanFrame f;
          f.id = 0x500;
          f.dlc = 8;
          if (sink->send(f) != lidarwx::CanSendResult::queued) ++busy;
          to_queued.push_back(lidarwx::host::monotonic_now_us() - sent);
        }
        if (static_cast<int>(to_callback.size()) >= packets) executive->request_stop();
      },
      &error);
  sender.join();
  if (!ok) { std::fprintf(stderr, "%s\n", error.c_str()); return 1; }
  std::printf("io_latency: %d datagrams at 754/s, period %lld us, %s, sink %s, %u not queued\n",
              packets, static_cast<long long>(period_us), fifo > 0 ? "SCHED_FIFO" : "SCHED_OTHER",
              can.empty() ? "counting" : can.c_str(), busy);
  print("UDP send -> callback", to_callback);
  print("UDP send -> CAN queued", to_queued);
  const auto& s = executive->stats();
  std::printf("executive: %llu timer and %llu io wake-ups, %llu deadline misses, max timer latency %lld us\n",
              static_cast<unsigned long long>(s.timer_wakeups),
              static_cast<unsigned long long>(s.io_wakeups),
              static_cast<unsigned long long>(s.deadline_misses),
              static_cast<long long>(s.max_timer_latency_us));
  return to_callback.size() == static_cast<std::size_t>(packets) ? 0 : 1;
}
