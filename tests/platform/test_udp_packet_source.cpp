// UdpPacketSource on loopback: order and content, size limits, the source filter, batching,
// receive times, IPv6.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "lidarwx/linux/clock.hpp"
#include "lidarwx/linux/udp_packet_source.hpp"
#include "platform/udp_test_util.hpp"

namespace lidarwx::host {
namespace {

using test::pattern;
using test::UdpSender;

std::unique_ptr<UdpPacketSource> open_source(UdpSourceConfig config) {
  std::string error;
  auto source = UdpPacketSource::open(config, &error);
  EXPECT_NE(source, nullptr) << error;
  return source;
}

UdpSourceConfig loopback() {
  UdpSourceConfig config;
  config.bind_address = "127.0.0.1";
  config.port = 0;
  return config;
}

// Waits until the kernel has queued `count` datagrams (loopback delivery is synchronous,
// but give the scheduler a moment on a loaded machine).
void settle() { std::this_thread::sleep_for(std::chrono::milliseconds(5)); }

TEST(UdpPacketSource, DeliversEveryDatagramInOrderByteIdentical) {
  auto source = open_source(loopback());
  ASSERT_TRUE(source);
  UdpSender sender;
  ASSERT_TRUE(sender.ok());
  std::vector<std::vector<std::uint8_t>> sent;
  for (std::uint8_t i = 0; i < 20; ++i) {
    sent.push_back(pattern(100U + i * 50U, i));
    ASSERT_TRUE(sender.send("127.0.0.1", source->port(), sent.back()));
  }
  settle();
  std::uint8_t buffer[2048];
  std::size_t size = 0;
  MonotonicUs t = 0;
  MonotonicUs previous = 0;
  for (const auto& expected : sent) {
    ASSERT_TRUE(source->poll(buffer, sizeof buffer, size, t));
    ASSERT_EQ(size, expected.size());
    EXPECT_TRUE(std::equal(expected.begin(), expected.end(), buffer));
    EXPECT_GE(t, previous);
    EXPECT_LE(t, monotonic_now_us());
    previous = t;
  }
  EXPECT_FALSE(source->poll(buffer, sizeof buffer, size, t));
  EXPECT_EQ(source->counters().received, sent.size());
  EXPECT_EQ(source->counters().dropped_oversize, 0U);
}

TEST(UdpPacketSource, ReturnsAtOnceWhenNothingIsPending) {
  auto source = open_source(loopback());
  ASSERT_TRUE(source);
  std::uint8_t buffer[64];
  std::size_t size = 0;
  MonotonicUs t = 0;
  const MonotonicUs before = monotonic_now_us();
  for (int i = 0; i < 1000; ++i) {
    ASSERT_FALSE(source->poll(buffer, sizeof buffer, size, t));
  }
  EXPECT_LT(monotonic_now_us() - before, 500000);  // 1000 empty polls, far from blocking
  EXPECT_EQ(source->counters().recv_errors, 0U);
}

TEST(UdpPacketSource, DropsDatagramsLongerThanTheCallersCapacity) {
  auto source = open_source(loopback());
  ASSERT_TRUE(source);
  UdpSender sender;
  ASSERT_TRUE(sender.send("127.0.0.1", source->port(), pattern(1206, 1)));
  ASSERT_TRUE(sender.send("127.0.0.1", source->port(), pattern(1207, 2)));
  ASSERT_TRUE(sender.send("127.0.0.1", source->port(), pattern(512, 3)));
  settle();
  std::uint8_t buffer[1206];
  std::size_t size = 0;
  MonotonicUs t = 0;
  ASSERT_TRUE(source->poll(buffer, sizeof buffer, size, t));
  EXPECT_EQ(size, 1206U);
  ASSERT_TRUE(source->poll(buffer, sizeof buffer, size, t));
  EXPECT_EQ(size, 512U);
  EXPECT_EQ(buffer[0], 3U);
  EXPECT_FALSE(source->poll(buffer, sizeof buffer, size, t));
  EXPECT_EQ(source->counters().dropped_oversize, 1U);
  EXPECT_EQ(source->counters().received, 2U);
}

TEST(UdpPacketSource, DetectsDatagramsTruncatedByTheRingSlot) {
  UdpSourceConfig config = loopback();
  config.slot_size = 600;
  auto source = open_source(config);
  ASSERT_TRUE(source);
  UdpSender sender;
  ASSERT_TRUE(sender.send("127.0.0.1", source->port(), pattern(601, 1)));
  ASSERT_TRUE(sender.send("127.0.0.1", source->port(), pattern(600, 2)));
  settle();
  std::uint8_t buffer[4096];  // the caller could take it; the slot could not
  std::size_t size = 0;
  MonotonicUs t = 0;
  ASSERT_TRUE(source->poll(buffer, sizeof buffer, size, t));
  EXPECT_EQ(size, 600U);
  EXPECT_EQ(buffer[0], 2U);
  EXPECT_EQ(source->counters().dropped_oversize, 1U);
}

TEST(UdpPacketSource, DropsShortDatagrams) {
  UdpSourceConfig config = loopback();
  config.min_size = 100;
  auto source = open_source(config);
  ASSERT_TRUE(source);
  UdpSender sender;
  ASSERT_TRUE(sender.send("127.0.0.1", source->port(), pattern(99, 1)));
  ASSERT_TRUE(sender.send("127.0.0.1", source->port(), {}));
  ASSERT_TRUE(sender.send("127.0.0.1", source->port(), pattern(100, 2)));
  settle();
  std::uint8_t buffer[2048];
  std::size_t size = 0;
  MonotonicUs t = 0;
  ASSERT_TRUE(source->poll(buffer, sizeof buffer, size, t));
  EXPECT_EQ(size, 100U);
  EXPECT_FALSE(source->poll(buffer, sizeof buffer, size, t));
  EXPECT_EQ(source->counters().dropped_short, 2U);
}

TEST(UdpPacketSource, FiltersOnTheSendersAddress) {
  UdpSourceConfig config = loopback();
  config.source_address = "127.0.0.2";
  auto source = open_source(config);
  ASSERT_TRUE(source);
  UdpSender other("127.0.0.1");
  UdpSender sensor("127.0.0.2");
  ASSERT_TRUE(other.ok());
  ASSERT_TRUE(sensor.ok());
  ASSERT_TRUE(other.send("127.0.0.1", source->port(), pattern(200, 1)));
  ASSERT_TRUE(sensor.send("127.0.0.1", source->port(), pattern(200, 2)));
  ASSERT_TRUE(other.send("127.0.0.1", source->port(), pattern(200, 3)));
  settle();
  std::uint8_t buffer[2048];
  std::size_t size = 0;
  MonotonicUs t = 0;
  ASSERT_TRUE(source->poll(buffer, sizeof buffer, size, t));
  EXPECT_EQ(buffer[0], 2U);
  EXPECT_FALSE(source->poll(buffer, sizeof buffer, size, t));
  EXPECT_EQ(source->counters().filtered_source, 2U);
  EXPECT_EQ(source->counters().received, 1U);
}

TEST(UdpPacketSource, ReceivesInBatchesOfTheRingSize) {
  UdpSourceConfig config = loopback();
  config.ring_slots = 4;
  auto source = open_source(config);
  ASSERT_TRUE(source);
  UdpSender sender;
  for (std::uint8_t i = 0; i < 10; ++i) {
    ASSERT_TRUE(sender.send("127.0.0.1", source->port(), pattern(64, i)));
  }
  settle();
  std::uint8_t buffer[2048];
  std::size_t size = 0;
  MonotonicUs t = 0;
  for (std::uint8_t i = 0; i < 10; ++i) {
    ASSERT_TRUE(source->poll(buffer, sizeof buffer, size, t));
    EXPECT_EQ(buffer[0], i);
  }
  EXPECT_FALSE(source->poll(buffer, sizeof buffer, size, t));
  EXPECT_EQ(source->counters().batches, 3U);  // 4 + 4 + 2
}

// The kernel stamp keeps the arrival time of a datagram that waited in the socket; the
// batch clock only knows when it was read.
TEST(UdpPacketSource, KernelTimestampsGiveTheArrivalTime) {
  for (const bool kernel : {true, false}) {
    UdpSourceConfig config = loopback();
    config.kernel_timestamps = kernel;
    auto source = open_source(config);
    ASSERT_TRUE(source);
    UdpSender sender;
    // The kernel switches receive stamping on with deferred work after the first socket asks
    // for it; a datagram arriving before that is stamped when it is read.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const MonotonicUs sent_at = monotonic_now_us();
    ASSERT_TRUE(sender.send("127.0.0.1", source->port(), pattern(64, 1)));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::uint8_t buffer[2048];
    std::size_t size = 0;
    MonotonicUs t = 0;
    ASSERT_TRUE(source->poll(buffer, sizeof buffer, size, t));
    const MonotonicUs read_at = monotonic_now_us();
    EXPECT_LE(t, read_at);
    if (kernel) {
      EXPECT_GE(t, sent_at - 2000);  // clock pair error: far below a millisecond
      EXPECT_LT(t - sent_at, 25000) << "arrival " << (t - sent_at) << " us after the send";
    } else {
      EXPECT_GE(t - sent_at, 50000);
    }
  }
}

TEST(UdpPacketSource, Ipv6AndDualStack) {
  UdpSourceConfig config;
  config.bind_address = "::";
  config.port = 0;
  config.source_address = "127.0.0.1";  // an IPv4 filter on a dual-stack socket
  std::string error;
  auto source = UdpPacketSource::open(config, &error);
  if (!source) {
    GTEST_SKIP() << "no IPv6 here: " << error;
  }
  UdpSender v4("127.0.0.1");
  ASSERT_TRUE(v4.send("127.0.0.1", source->port(), pattern(80, 4)));
  UdpSender v6("::1");
  if (v6.ok()) {
    ASSERT_TRUE(v6.send("::1", source->port(), pattern(80, 6)));  // filtered: not 127.0.0.1
  }
  settle();
  std::uint8_t buffer[2048];
  std::size_t size = 0;
  MonotonicUs t = 0;
  ASSERT_TRUE(source->poll(buffer, sizeof buffer, size, t));
  EXPECT_EQ(buffer[0], 4U);
  EXPECT_FALSE(source->poll(buffer, sizeof buffer, size, t));
  EXPECT_EQ(source->counters().filtered_source, v6.ok() ? 1U : 0U);
}

TEST(UdpPacketSource, OpenFailsWithAReason) {
  std::string error;
  UdpSourceConfig config = loopback();
  config.bind_address = "not-an-address";
  EXPECT_EQ(UdpPacketSource::open(config, &error), nullptr);
  EXPECT_NE(error.find("not-an-address"), std::string::npos) << error;

  auto first = open_source(loopback());
  ASSERT_TRUE(first);
  config = loopback();
  config.port = first->port();
  error.clear();
  EXPECT_EQ(UdpPacketSource::open(config, &error), nullptr);
  EXPECT_NE(error.find("Address already in use"), std::string::npos) << error;

  config = loopback();
  config.source_address = "::1";
  error.clear();
  EXPECT_EQ(UdpPacketSource::open(config, &error), nullptr);
  EXPECT_NE(error.find("IPv6 source filter"), std::string::npos) << error;
}

}  // namespace
}  // namespace lidarwx::host

namespace lidarwx::host {
namespace {

// After a short batch the socket was empty: poll() stops trying it until the next
// wake-up, and a datagram that arrived meanwhile is delivered after begin_wakeup().
TEST(UdpPacketSource, AfterADrainedBatchPollWaitsForTheNextWakeup) {
  auto source = open_source(loopback());
  ASSERT_TRUE(source);
  test::UdpSender sender;
  ASSERT_TRUE(sender.ok());
  for (std::uint8_t i = 0; i < 3; ++i) {
    ASSERT_TRUE(sender.send("127.0.0.1", source->port(), test::pattern(200, i)));
  }
  settle();
  std::vector<std::uint8_t> buffer(2048);
  std::size_t size = 0;
  MonotonicUs t = 0;
  source->begin_wakeup();
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(source->poll(buffer.data(), buffer.size(), size, t)) << i;
  }
  EXPECT_FALSE(source->poll(buffer.data(), buffer.size(), size, t));
  ASSERT_TRUE(sender.send("127.0.0.1", source->port(), test::pattern(200, 9)));
  settle();
  EXPECT_FALSE(source->poll(buffer.data(), buffer.size(), size, t))
      << "drained: no system call until the next wake-up";
  source->begin_wakeup();
  ASSERT_TRUE(source->poll(buffer.data(), buffer.size(), size, t));
  EXPECT_EQ(std::vector<std::uint8_t>(buffer.begin(), buffer.begin() + static_cast<long>(size)),
            test::pattern(200, 9));
  EXPECT_EQ(source->counters().received, 4U);
}

}  // namespace
}  // namespace lidarwx::host
