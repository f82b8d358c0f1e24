// Writes a fixed set of frames with CandumpLogSink and a scripted clock, for
// check_candump_log.py (which reads the file with python-can and can-utils' log2asc).
// Usage: write_candump_log OUT.log
#include <cstdio>
#include <string>

#include "lidarwx/linux/candump_log_sink.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: write_candump_log OUT.log\n");
    return 2;
  }
  struct Entry {
    std::int64_t offset_us;
    std::uint32_t id;
    bool extended;
    std::uint8_t dlc;
    std::uint8_t data[8];
  };
  // Keep in step with FRAMES in check_candump_log.py.
  const Entry entries[] = {
      {0, 0x5A0, false, 8, {0x00, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77}},
      {10000, 0x18FEF1FE, true, 3, {0xAB, 0xCD, 0x0F}},
      {20001, 0x001, false, 0, {}},
      {30999, 0x7FF, false, 1, {0xFF}},
      {1000000, 0x42, true, 2, {0x01, 0x02}},
      {1234567, 0x1FFFFFFF, true, 8, {0xDE, 0xAD, 0xBE, 0xEF, 0x00, 0x01, 0x02, 0x03}},
  };
  constexpr std::int64_t kStart = 1700000000000000;
  std::int64_t now = kStart;
  std::string error;
  auto sink = lidarwx::host::CandumpLogSink::open(argv[1], "vcan0", [&now]() { return now; },
                                                  &error);
  if (!sink) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  for (const Entry& e : entries) {
    lidarwx::CanFrame f;
    f.id = e.id;
    f.extended = e.extended;
    f.dlc = e.dlc;
    for (int i = 0; i < 8; ++i) {
      f.data[static_cast<std::size_t>(i)] = e.data[i];
    }
    now = kStart + e.offset_us;
    if (sink->send(f) != lidarwx::CanSendResult::queued) {
      std::fprintf(stderr, "send failed\n");
      return 1;
    }
  }
  return 0;
}
