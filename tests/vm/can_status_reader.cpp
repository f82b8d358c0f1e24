// Reads the weather status frames (0x5A0) from a SocketCAN interface for a while and checks
// them as a consumer would, independently of the library: E2E Profile 1 CRC (CRC-8 0x1D,
// start 0, Data ID 0x05A0 low then high byte, bytes 1..7), alive counter +1 mod 15 without
// gaps, the cycle, and that the weather became valid. Prints PASS or FAIL; exit 0 on PASS.
// Usage: can_status_reader IFACE SECONDS [MIN_VALID_FRAMES]
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace {

std::uint8_t crc8_p1(const std::uint8_t* data, std::uint16_t data_id) {
  std::uint8_t crc = 0;
  auto feed = [&](std::uint8_t b) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) {
      crc = (crc & 0x80) ? static_cast<std::uint8_t>((crc << 1) ^ 0x1D)
                         : static_cast<std::uint8_t>(crc << 1);
    }
  };
  feed(static_cast<std::uint8_t>(data_id & 0xFF));
  feed(static_cast<std::uint8_t>(data_id >> 8));
  for (int i = 1; i < 8; ++i) feed(data[i]);
  return crc;
}

double now_s() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s IFACE SECONDS [MIN_VALID_FRAMES]\n", argv[0]);
    return 2;
  }
  const double seconds = std::atof(argv[2]);
  const int min_valid = argc > 3 ? std::atoi(argv[3]) : 1;
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  sockaddr_can a{};
  a.can_family = AF_CAN;
  a.can_ifindex = static_cast<int>(::if_nametoindex(argv[1]));
  can_filter filter{0x5A0, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG};
  if (fd < 0 || a.can_ifindex == 0 ||
      ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof filter) != 0 ||
      ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    std::printf("can_status_reader: FAIL: cannot open %s\n", argv[1]);
    return 1;
  }
  int frames = 0, bad_crc = 0, gaps = 0, valid = 0, bad_cycle = 0;
  int last_counter = -1;
  double last_t = 0, first_t = 0;
  const double end = now_s() + seconds;
  pollfd p{fd, POLLIN, 0};
  while (now_s() < end) {
    if (::poll(&p, 1, 100) != 1) continue;
    can_frame f{};
    if (::read(fd, &f, sizeof f) != static_cast<ssize_t>(sizeof f) || f.can_dlc != 8) continue;
    const double t = now_s();
    const int counter = f.data[1] & 0x0F;
    if (f.data[0] != crc8_p1(f.data, 0x05A0)) ++bad_crc;
    if (last_counter >= 0 && (last_counter + 1) % 15 != counter) ++gaps;
    if (counter > 14) ++gaps;
    if (frames > 0 && (t - last_t < 0.05 || t - last_t > 0.15)) ++bad_cycle;
    if ((f.data[7] >> 4) & 1) ++valid;
    if (frames == 0) first_t = t;
    last_counter = counter;
    last_t = t;
    ++frames;
  }
  const double span = frames > 1 ? last_t - first_t : 0;
  // At least as many frames as the slowest mean cycle allowed below gives (115 ms).
  const int expected = static_cast<int>(seconds / 0.115) - 1;
  // The VM runs under software emulation on a shared host: single frames may arrive late
  // (a 250 ms stall of the emulated CPU was seen in CI), so only the mean cycle is checked
  // here; the per-frame cycle is checked on the host by the daemon_loopback test.
  // The daemon sends frame-synchronously: one status per frame end, at least half a cycle
  // apart. The sender loops a 400-packet recording (5.3 revolutions), and every loop adds
  // a short frame at the jump, so 13 loops in 7 s give about 79 frame ends instead of 70:
  // a mean cycle near 90 ms, not 100. The bounds allow that and catch a missing timer
  // (slower than 115 ms) or statuses faster than the half-cycle rule permits.
  const double mean_cycle = frames > 1 ? span / (frames - 1) : 0.0;
  const bool pass = frames >= expected && bad_crc == 0 && gaps == 0 && valid >= min_valid &&
                    mean_cycle > 0.075 && mean_cycle < 0.115;
  std::printf("can_status_reader: %d status frames in %.2f s (mean cycle %.1f ms), %d bad CRC, "
              "%d counter gaps, %d off-cycle, %d with WeatherValid: %s\n",
              frames, span, frames > 1 ? 1000 * span / (frames - 1) : 0.0, bad_crc, gaps,
              bad_cycle, valid, pass ? "PASS" : "FAIL");
  return pass ? 0 : 1;
}
