// CandumpLogSink: the exact line format. SocketCanSink on the host: clear open() errors
// (the real send path is tested inside the VM, tests/vm/socketcan_sink_check.cpp).
#include <gtest/gtest.h>

#include <cerrno>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "lidarwx/linux/candump_log_sink.hpp"
#include "lidarwx/linux/socketcan_sink.hpp"

namespace lidarwx::host {
namespace {

CanFrame frame(std::uint32_t id, bool extended, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.dlc = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (std::uint8_t b : bytes) {
    f.data[i++] = b;
  }
  return f;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CandumpLogSink, WritesTheCandumpLineFormat) {
  const std::string path = ::testing::TempDir() + "candump_format.log";
  std::int64_t now = 1700000000123456;
  std::string error;
  auto sink = CandumpLogSink::open(path, "vcan0", [&now]() { return now; }, &error);
  ASSERT_TRUE(sink) << error;
  EXPECT_EQ(sink->send(frame(0x5A0, false, {0x00, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77})),
            CanSendResult::queued);
  // Read back before the sink is closed: every line is flushed.
  EXPECT_EQ(slurp(path), "(1700000000.123456) vcan0 5A0#0011223344556677\n");
  now = 5;  // 5 us after the epoch of a monotonic clock
  EXPECT_EQ(sink->send(frame(0x18FEF1FE, true, {0xAB, 0xcd, 0x0f})), CanSendResult::queued);
  now = 61000000;
  EXPECT_EQ(sink->send(frame(0x001, false, {})), CanSendResult::queued);
  EXPECT_EQ(sink->send(frame(0x00000042, true, {0xFF})), CanSendResult::queued);
  CanFrame too_long = frame(0x100, false, {1});
  too_long.dlc = 9;
  EXPECT_EQ(sink->send(too_long), CanSendResult::failed);
  EXPECT_EQ(sink->send(frame(0x800, false, {1})), CanSendResult::failed);  // not 11-bit
  EXPECT_EQ(sink->send(frame(0x20000000, true, {1})), CanSendResult::failed);  // not 29-bit
  EXPECT_EQ(sink->written(), 4U);
  EXPECT_EQ(sink->failed(), 3U);
  EXPECT_EQ(slurp(path),
            "(1700000000.123456) vcan0 5A0#0011223344556677\n"
            "(0000000000.000005) vcan0 18FEF1FE#ABCD0F\n"
            "(0000000061.000000) vcan0 001#\n"
            "(0000000061.000000) vcan0 00000042#FF\n");
}

TEST(CandumpLogSink, PosixClockGivesCurrentTime) {
  const std::int64_t a = posix_clock_us(CLOCK_REALTIME)();
  EXPECT_GT(a, std::int64_t{1600000000} * 1000000);  // after 2020
  const std::int64_t m1 = posix_clock_us(CLOCK_MONOTONIC)();
  const std::int64_t m2 = posix_clock_us(CLOCK_MONOTONIC)();
  EXPECT_LE(m1, m2);
  EXPECT_LT(m2, a);
}

TEST(CandumpLogSink, RejectsInterfaceNamesTheReadersCannotSplit) {
  std::string error;
  auto clock = posix_clock_us(CLOCK_REALTIME);
  EXPECT_EQ(CandumpLogSink::open(::testing::TempDir() + "x.log", "can 0", clock, &error),
            nullptr);
  EXPECT_NE(error.find("white space"), std::string::npos) << error;
  error.clear();
  EXPECT_EQ(CandumpLogSink::open("/nonexistent-dir/x.log", "can0", clock, &error), nullptr);
  EXPECT_NE(error.find("/nonexistent-dir/x.log"), std::string::npos) << error;
}

TEST(CandumpLogSink, AFailingWriteIsReportedUntilTheNextGoodOne) {
  std::string error;
  auto full = CandumpLogSink::open("/dev/full", "can0", []() { return 0; }, &error);
  ASSERT_TRUE(full) << error;
  EXPECT_FALSE(full->failing());
  EXPECT_EQ(full->send(frame(0x5A0, false, {1})), CanSendResult::failed);
  EXPECT_TRUE(full->failing());
  EXPECT_EQ(full->last_errno(), ENOSPC);
  EXPECT_EQ(full->failed(), 1U);
  EXPECT_EQ(full->written(), 0U);
  // An invalid frame is not the output's fault: a good log stays good.
  const std::string path = ::testing::TempDir() + "candump_invalid.log";
  auto good = CandumpLogSink::open(path, "can0", []() { return 0; }, &error);
  ASSERT_TRUE(good) << error;
  EXPECT_EQ(good->send(frame(0x800, false, {1})), CanSendResult::failed);
  EXPECT_FALSE(good->failing());
}

TEST(CandumpLogSink, ReopenAppendsToTheFileAtThePath) {
  const std::string path = ::testing::TempDir() + "candump_rotate.log";
  std::string error;
  auto sink = CandumpLogSink::open(path, "can0", []() { return 1000000; }, &error);
  ASSERT_TRUE(sink) << error;
  EXPECT_EQ(sink->send(frame(0x5A0, false, {1})), CanSendResult::queued);
  ASSERT_EQ(std::rename(path.c_str(), (path + ".1").c_str()), 0);  // logrotate moves it
  EXPECT_EQ(sink->send(frame(0x5A0, false, {2})), CanSendResult::queued);  // still the old file
  ASSERT_TRUE(sink->reopen(&error)) << error;
  EXPECT_EQ(sink->send(frame(0x5A0, false, {3})), CanSendResult::queued);
  EXPECT_EQ(slurp(path + ".1"), "(0000000001.000000) can0 5A0#01\n(0000000001.000000) can0 5A0#02\n");
  EXPECT_EQ(slurp(path), "(0000000001.000000) can0 5A0#03\n");
  ASSERT_TRUE(sink->reopen(&error)) << error;  // not moved: appends, never truncates
  EXPECT_EQ(sink->send(frame(0x5A0, false, {4})), CanSendResult::queued);
  EXPECT_EQ(slurp(path), "(0000000001.000000) can0 5A0#03\n(0000000001.000000) can0 5A0#04\n");
  EXPECT_EQ(sink->reopened(), 2U);
}

TEST(SocketCanSink, MissingInterfaceIsAClearError) {
  SocketCanConfig config;
  config.interface = "lwxnone0";
  std::string error;
  EXPECT_EQ(SocketCanSink::open(config, &error), nullptr);
  EXPECT_NE(error.find("'lwxnone0' does not exist"), std::string::npos) << error;
}

TEST(SocketCanSink, NonCanInterfaceOrNoKernelSupportIsAClearError) {
  // Here the kernel has no CAN (EAFNOSUPPORT); with CAN, lo is rejected as not CAN.
  SocketCanConfig config;
  config.interface = "lo";
  std::string error;
  EXPECT_EQ(SocketCanSink::open(config, &error), nullptr);
  const bool no_kernel = error.find("SocketCAN is not supported by this kernel") != std::string::npos;
  const bool not_can = error.find("'lo' is not a CAN interface") != std::string::npos;
  EXPECT_TRUE(no_kernel || not_can) << error;
}

TEST(SocketCanSink, OverlongInterfaceName) {
  SocketCanConfig config;
  config.interface = "a-very-long-interface-name";
  std::string error;
  EXPECT_EQ(SocketCanSink::open(config, &error), nullptr);
  EXPECT_NE(error.find("longer than 15"), std::string::npos) << error;
}

}  // namespace
}  // namespace lidarwx::host
