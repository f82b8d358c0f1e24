// CyclicExecutive: absolute periods, wake-up on packet arrival, deadline misses, signals.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <thread>

#include "lidarwx/linux/clock.hpp"
#include "lidarwx/linux/cyclic_executive.hpp"
#include "lidarwx/linux/udp_packet_source.hpp"
#include "platform/udp_test_util.hpp"

namespace lidarwx::host {
namespace {

std::unique_ptr<CyclicExecutive> make(std::int64_t period_us, bool signals = false) {
  ExecutiveConfig config;
  config.period_us = period_us;
  config.stop_on_signals = signals;
  std::string error;
  auto executive = CyclicExecutive::create(config, &error);
  EXPECT_TRUE(executive) << error;
  return executive;
}

TEST(CyclicExecutive, RunsAtThePeriodWithoutDrift) {
  auto executive = make(5000);
  ASSERT_TRUE(executive);
  std::vector<MonotonicUs> calls;
  const MonotonicUs start = monotonic_now_us();
  std::string error;
  ASSERT_TRUE(executive->run(
      [&](MonotonicUs now) {
        calls.push_back(now);
        if (calls.size() == 40) {
          executive->request_stop();
        }
      },
      &error))
      << error;
  ASSERT_EQ(calls.size(), 40U);
  const ExecutiveStats& s = executive->stats();
  // Every call was a timer wake-up, and the k-th deadline is start + k * period: the 40th
  // call cannot come before 40 periods (relative sleeps would too, absolute ones do not
  // add the wake-up latency period after period).
  EXPECT_EQ(s.timer_wakeups, 40U);
  EXPECT_EQ(s.io_wakeups, 0U);
  const MonotonicUs last_expected = start + 40 * 5000;
  EXPECT_GE(calls.back(), last_expected - 10);
  // Drift check, loose for a shared machine: within 20 ms of the ideal 200 ms.
  EXPECT_LT(calls.back() - last_expected, 20000);
  std::printf("period 5 ms: max timer latency %lld us, misses %llu\n",
              static_cast<long long>(s.max_timer_latency_us),
              static_cast<unsigned long long>(s.deadline_misses));
}

TEST(CyclicExecutive, CallsBackWhenAPacketArrivesNotOnlyAtThePeriod) {
  UdpSourceConfig udp;
  udp.bind_address = "127.0.0.1";
  udp.port = 0;
  std::string error;
  auto source = UdpPacketSource::open(udp, &error);
  ASSERT_TRUE(source) << error;
  auto executive = make(200000);  // 200 ms: far longer than the packet gaps
  ASSERT_TRUE(executive);
  ASSERT_TRUE(executive->watch(source->fd(), &error)) << error;

  constexpr int kPackets = 100;
  std::thread sender([port = source->port()]() {
    test::UdpSender s;
    for (int i = 0; i < kPackets; ++i) {
      std::this_thread::sleep_for(std::chrono::microseconds(2000));
      const MonotonicUs t = monotonic_now_us();
      std::vector<std::uint8_t> bytes(1206);
      std::memcpy(bytes.data(), &t, sizeof t);
      s.send("127.0.0.1", port, bytes);
    }
  });
  std::vector<std::int64_t> latency;  // send to callback, microseconds
  std::uint8_t buffer[1500];
  ASSERT_TRUE(executive->run(
      [&](MonotonicUs now) {
        std::size_t size = 0;
        MonotonicUs received = 0;
        while (source->poll(buffer, sizeof buffer, size, received)) {
          MonotonicUs sent = 0;
          std::memcpy(&sent, buffer, sizeof sent);
          latency.push_back(now - sent);
        }
        if (latency.size() == kPackets) {
          executive->request_stop();
        }
      },
      &error))
      << error;
  sender.join();
  ASSERT_EQ(latency.size(), static_cast<std::size_t>(kPackets));
  std::sort(latency.begin(), latency.end());
  const std::int64_t p50 = latency[kPackets / 2];
  const std::int64_t p99 = latency[kPackets * 99 / 100];
  std::printf("send to callback on loopback: p50 %lld us, p99 %lld us, max %lld us\n",
              static_cast<long long>(p50), static_cast<long long>(p99),
              static_cast<long long>(latency.back()));
  // Woken only by the 200 ms timer, the median would be about 100 ms.
  EXPECT_LT(p50, 10000);
  EXPECT_GE(executive->stats().io_wakeups, 10U);
}

TEST(CyclicExecutive, CountsDeadlineMisses) {
  auto executive = make(2000);
  ASSERT_TRUE(executive);
  int calls = 0;
  std::string error;
  ASSERT_TRUE(executive->run(
      [&](MonotonicUs) {
        if (++calls == 2) {
          std::this_thread::sleep_for(std::chrono::milliseconds(11));  // > 5 periods
        }
        if (calls == 4) {
          executive->request_stop();
        }
      },
      &error));
  EXPECT_GE(executive->stats().deadline_misses, 4U);
  EXPECT_GE(executive->stats().late_wakeups, 1U);
  EXPECT_GE(executive->stats().max_callback_us, 11000);
}

TEST(CyclicExecutive, StopsCleanlyOnSigterm) {
  auto executive = make(10000, true);
  ASSERT_TRUE(executive);
  // Created before the thread: the thread inherits the blocked mask, so the signal goes
  // to the signalfd and not to the default handler.
  std::thread killer([]() {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ::kill(::getpid(), SIGTERM);
  });
  int calls = 0;
  std::string error;
  ASSERT_TRUE(executive->run([&](MonotonicUs) { ++calls; }, &error)) << error;
  killer.join();
  EXPECT_EQ(executive->stats().stop_signal, SIGTERM);
  EXPECT_GE(calls, 2);
}

TEST(CyclicExecutive, NotifySignalsCallTheHandlerAndRunGoesOn) {
  ExecutiveConfig config;
  config.period_us = 10000;
  config.notify_signals = {SIGHUP};
  std::string error;
  auto executive = CyclicExecutive::create(config, &error);
  ASSERT_TRUE(executive) << error;
  int hups = 0;
  executive->set_signal_handler([&hups](int sig) { hups += sig == SIGHUP ? 1 : 100; });
  std::thread sender([]() {
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
    ::kill(::getpid(), SIGHUP);
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
    ::kill(::getpid(), SIGTERM);
  });
  int calls_after_hup = 0;
  ASSERT_TRUE(executive->run([&](MonotonicUs) { calls_after_hup += hups; }, &error)) << error;
  sender.join();
  EXPECT_EQ(hups, 1);
  EXPECT_GE(calls_after_hup, 2);  // still running after the SIGHUP
  EXPECT_EQ(executive->stats().notified_signals, 1U);
  EXPECT_EQ(executive->stats().stop_signal, SIGTERM);
}

TEST(CyclicExecutive, RefusesTheStopSignalsAsNotifySignals) {
  ExecutiveConfig config;
  config.notify_signals = {SIGINT};
  std::string error;
  EXPECT_EQ(CyclicExecutive::create(config, &error), nullptr);
  EXPECT_NE(error.find("notify signal"), std::string::npos) << error;
}

TEST(CyclicExecutive, RealTimeOptionsFailSoftly) {
  ExecutiveConfig config;
  config.period_us = 1000;
  config.fifo_priority = 10;
  config.lock_memory = true;
  config.stop_on_signals = false;
  std::string error;
  {
    auto executive = CyclicExecutive::create(config, &error);
    ASSERT_TRUE(executive) << error;
    for (const std::string& w : executive->warnings()) {
      std::printf("real-time warning (not fatal): %s\n", w.c_str());
    }
    bool fifo_warned = false;
    for (const std::string& w : executive->warnings()) {
      fifo_warned = fifo_warned || w.rfind("SCHED_FIFO 10: ", 0) == 0;
    }
    EXPECT_TRUE(fifo_warned || sched_getscheduler(0) == SCHED_FIFO);
  }
  EXPECT_NE(sched_getscheduler(0), SCHED_FIFO);  // restored by the destructor
  config.period_us = 0;
  EXPECT_EQ(CyclicExecutive::create(config, &error), nullptr);
}

}  // namespace
}  // namespace lidarwx::host
