// Sends a raw file of back-to-back 1206-byte VLP-16 payloads over UDP at a fixed rate,
// looping, for the VM daemon test (static: the VM has no libpcap, no libc). Each pass
// shifts the sensor timestamps (bytes 1200..1203, microseconds past the hour) so the stream
// stays monotonic across the loop seam.
// Usage: udp_payload_sender FILE HOST PORT RATE_PER_S SECONDS
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: %s FILE HOST PORT RATE_PER_S SECONDS\n", argv[0]);
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  constexpr std::size_t kSize = 1206;
  const std::size_t packets = bytes.size() / kSize;
  if (packets < 2) {
    std::fprintf(stderr, "udp_payload_sender: %s: no payloads\n", argv[1]);
    return 1;
  }
  auto stamp = [&](std::size_t i) {
    std::uint32_t s = 0;
    std::memcpy(&s, &bytes[i * kSize + 1200], 4);  // little-endian host (x86-64)
    return s;
  };
  const std::uint32_t span = stamp(packets - 1) - stamp(0);
  const std::uint32_t pass_us = span + span / static_cast<std::uint32_t>(packets - 1);
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(std::atoi(argv[3])));
  if (fd < 0 || ::inet_pton(AF_INET, argv[2], &to.sin_addr) != 1) {
    std::fprintf(stderr, "udp_payload_sender: bad address %s\n", argv[2]);
    return 1;
  }
  const double rate = std::atof(argv[4]);
  const long long total = static_cast<long long>(rate * std::atof(argv[5]));
  const long long period_ns = static_cast<long long>(1e9 / rate);
  timespec next{};
  ::clock_gettime(CLOCK_MONOTONIC, &next);
  long long sent = 0;
  long long errors = 0;
  std::uint8_t buf[kSize];
  for (long long n = 0; n < total; ++n) {
    const std::size_t i = static_cast<std::size_t>(n) % packets;
    const std::uint64_t pass = static_cast<std::uint64_t>(n) / packets;
    std::memcpy(buf, &bytes[i * kSize], kSize);
    const std::uint32_t s =
        static_cast<std::uint32_t>((stamp(i) + pass * pass_us) % 3600000000ULL);
    std::memcpy(buf + 1200, &s, 4);
    if (::sendto(fd, buf, kSize, 0, reinterpret_cast<sockaddr*>(&to), sizeof to) ==
        static_cast<ssize_t>(kSize)) {
      ++sent;
    } else {
      ++errors;
    }
    next.tv_nsec += period_ns;
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  std::printf("udp_payload_sender: sent %lld datagrams (%lld errors) at %.0f/s\n", sent, errors,
              rate);
  return errors == 0 ? 0 : 1;
}
