// lidarwx replay FILE --to HOST:PORT [--speed X] [--loop | --loops N] [--from-port N]
// Sends the recording's lidar UDP payloads with their recorded timing. Every send has an
// absolute target time on CLOCK_MONOTONIC (clock_nanosleep TIMER_ABSTIME): lateness of one
// packet never shifts the next, so the replay does not drift.
#include <netdb.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "lidarwx/linux/capture_reader.hpp"
#include "lidarwx/linux/clock.hpp"
#include "lidarwx/time_resolution.hpp"
#include "lidarwx/vlp16_packet.hpp"
#include "pipeline_options.hpp"

namespace lidarwx::cli {

namespace {

struct ReplayArgs {
  std::string file;
  std::string to;
  double speed = 1.0;
  bool loop = false;
  unsigned loops = 1;
  unsigned from_port = 0;
  unsigned port = 2368;
  bool all_udp = false;
};

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop_signal(int) { g_stop = 1; }

/// "host:port", "[v6]:port".
bool split_host_port(const std::string& text, std::string* host, std::string* port) {
  if (!text.empty() && text[0] == '[') {
    const std::size_t close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':') {
      return false;
    }
    *host = text.substr(1, close - 1);
    *port = text.substr(close + 2);
  } else {
    const std::size_t colon = text.rfind(':');
    if (colon == std::string::npos || text.find(':') != colon) {
      return false;
    }
    *host = text.substr(0, colon);
    *port = text.substr(colon + 1);
  }
  return !host->empty() && !port->empty() &&
         port->find_first_not_of("0123456789") == std::string::npos;
}

/// Capture times of pcap records; for raw payload files the sensor's own timestamp
/// (microseconds past the hour, unwrapped). Made non-decreasing.
std::vector<std::int64_t> send_times(const std::vector<host::RecordedDatagram>& datagrams) {
  std::vector<std::int64_t> t(datagrams.size(), 0);
  std::int64_t hour_base = 0;
  std::int64_t previous_sensor = -1;
  for (std::size_t i = 0; i < datagrams.size(); ++i) {
    const host::RecordedDatagram& d = datagrams[i];
    if (d.host_time_us != kNoHostTime) {
      t[i] = d.host_time_us;
    } else if (d.bytes.size() == vlp16::kDataPacketSize) {
      const std::int64_t stamp = vlp16::packet_timestamp_us(d.bytes.data());
      if (previous_sensor >= 0 && stamp + 1800000000LL < previous_sensor) {
        hour_base += vlp16::kMicrosecondsPerHour;  // the stamp wrapped at the full hour
      }
      previous_sensor = stamp;
      t[i] = hour_base + stamp;
    } else {
      t[i] = i > 0 ? t[i - 1] : 0;
    }
    if (i > 0 && t[i] < t[i - 1]) {
      t[i] = t[i - 1];  // capture clock stepped back: send at once, keep the order
    }
  }
  return t;
}

int run_replay(const ReplayArgs& args) {
  host::CaptureOptions options;
  options.data_port = static_cast<std::uint16_t>(args.port);
  options.all_udp = args.all_udp;
  std::vector<host::RecordedDatagram> all;
  std::string error;
  if (!host::read_recording(args.file, options, &all, &error)) {
    std::fprintf(stderr, "lidarwx replay: %s\n", error.c_str());
    return 1;
  }
  std::vector<host::RecordedDatagram> datagrams;
  for (auto& d : all) {
    if (args.all_udp || d.dst_port == options.data_port) {
      datagrams.push_back(std::move(d));
    }
  }
  if (datagrams.empty()) {
    std::fprintf(stderr, "lidarwx replay: %s: no UDP datagrams to port %u%s\n",
                 args.file.c_str(), args.port, args.all_udp ? "" : " (try --port or --all-udp)");
    return 1;
  }
  const std::vector<std::int64_t> times = send_times(datagrams);
  const std::size_t n = datagrams.size();
  const std::int64_t span = times.back() - times.front();
  // The next pass starts one mean packet interval after the last packet of this one.
  const std::int64_t gap = n > 1 ? span / static_cast<std::int64_t>(n - 1) : 100000;
  const std::int64_t pass_length = span + gap;

  std::string host, port;
  if (!split_host_port(args.to, &host, &port)) {
    std::fprintf(stderr, "lidarwx replay: --to '%s': expected HOST:PORT or [IPV6]:PORT\n",
                 args.to.c_str());
    return 2;
  }
  addrinfo hints{};
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_flags = AI_NUMERICSERV;
  addrinfo* resolved = nullptr;
  if (const int rc = ::getaddrinfo(host.c_str(), port.c_str(), &hints, &resolved); rc != 0) {
    std::fprintf(stderr, "lidarwx replay: --to '%s': %s\n", args.to.c_str(), gai_strerror(rc));
    return 1;
  }
  std::unique_ptr<addrinfo, void (*)(addrinfo*)> guard(resolved, ::freeaddrinfo);
  const int fd = ::socket(resolved->ai_family, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    std::fprintf(stderr, "lidarwx replay: socket: %s\n", std::strerror(errno));
    return 1;
  }
  if (args.from_port != 0) {
    sockaddr_storage local{};
    socklen_t length = 0;
    if (resolved->ai_family == AF_INET6) {
      auto* a = reinterpret_cast<sockaddr_in6*>(&local);
      a->sin6_family = AF_INET6;
      a->sin6_addr = in6addr_any;
      a->sin6_port = htons(static_cast<std::uint16_t>(args.from_port));
      length = sizeof(sockaddr_in6);
    } else {
      auto* a = reinterpret_cast<sockaddr_in*>(&local);
      a->sin_family = AF_INET;
      a->sin_addr.s_addr = htonl(INADDR_ANY);
      a->sin_port = htons(static_cast<std::uint16_t>(args.from_port));
      length = sizeof(sockaddr_in);
    }
    const int on = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&local), length) != 0) {
      std::fprintf(stderr, "lidarwx replay: --from-port %u: %s\n", args.from_port,
                   std::strerror(errno));
      ::close(fd);
      return 1;
    }
  }

  struct sigaction action {};
  action.sa_handler = on_stop_signal;  // no SA_RESTART: the sleep returns EINTR
  sigemptyset(&action.sa_mask);
  struct sigaction old_int {}, old_term {};
  ::sigaction(SIGINT, &action, &old_int);
  ::sigaction(SIGTERM, &action, &old_term);

  ::prctl(PR_SET_TIMERSLACK, 1UL);  // wake at the target, not up to 50 us after it
  const unsigned passes = args.loop ? 0U : std::max(1U, args.loops);  // 0: until a signal
  const double speed = args.speed;
  const std::int64_t start = host::monotonic_now_us() + 2000;  // a short lead for the first
  std::uint64_t sent = 0, errors = 0, late_over_1ms = 0;
  std::int64_t max_late = 0, sum_late = 0, first_send = 0, last_send = 0;
  std::int64_t first_target = 0, last_target = 0;
  int last_error = 0;
  unsigned pass = 0;
  for (; !g_stop && (passes == 0 || pass < passes); ++pass) {
    const std::int64_t pass_offset = static_cast<std::int64_t>(pass) * pass_length;
    for (std::size_t i = 0; i < n && !g_stop; ++i) {
      const double recorded = static_cast<double>(pass_offset + (times[i] - times.front()));
      const std::int64_t target = start + static_cast<std::int64_t>(recorded / speed);
      const timespec at = host::from_us(target);
      while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr) == EINTR) {
        if (g_stop) {
          break;
        }
      }
      if (g_stop) {
        break;
      }
      const std::int64_t now = host::monotonic_now_us();
      const std::int64_t late = now > target ? now - target : 0;
      max_late = std::max(max_late, late);
      sum_late += late;
      late_over_1ms += late > 1000 ? 1U : 0U;
      const auto& bytes = datagrams[i].bytes;
      if (::sendto(fd, bytes.data(), bytes.size(), 0, resolved->ai_addr, resolved->ai_addrlen) !=
          static_cast<ssize_t>(bytes.size())) {
        ++errors;
        last_error = errno;
      }
      if (sent == 0) {
        first_send = now;
        first_target = target;
      }
      last_send = now;
      last_target = target;
      ++sent;
    }
  }
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
  ::close(fd);

  const double recorded_s = static_cast<double>(span) / 1e6;
  const double recorded_rate = span > 0 ? static_cast<double>(n - 1) / recorded_s : 0.0;
  const double achieved_s = static_cast<double>(last_send - first_send) / 1e6;
  const double achieved_rate = achieved_s > 0 ? static_cast<double>(sent - 1) / achieved_s : 0.0;
  // What the recording asked for the datagrams actually sent (passes and gaps included).
  const double target_s = static_cast<double>(last_target - first_target) / 1e6;
  const double completed_passes = static_cast<double>(sent) / static_cast<double>(n);
  std::fprintf(stderr,
               "replay: %s: %zu datagrams per pass over %.6f s recorded (%.1f packets/s)\n",
               args.file.c_str(), n, recorded_s, recorded_rate);
  std::fprintf(stderr,
               "replay: sent %" PRIu64 " datagrams (%.2f passes) to %s at speed %g in %.6f s: "
               "%.1f packets/s achieved vs %.1f packets/s recorded x speed; duration "
               "achieved/recorded %.4f\n",
               sent, completed_passes, args.to.c_str(), speed, achieved_s, achieved_rate,
               recorded_rate * speed, target_s > 0 ? achieved_s / target_s : 0.0);
  std::fprintf(stderr,
               "replay: lateness max %" PRId64 " us, mean %.1f us, %" PRIu64
               " over 1 ms; %" PRIu64 " send errors%s%s%s\n",
               max_late, sent ? static_cast<double>(sum_late) / static_cast<double>(sent) : 0.0,
               late_over_1ms, errors, errors ? " (last: " : "",
               errors ? std::strerror(last_error) : "", errors ? ")" : "");
  return errors == 0 ? 0 : 1;
}

}  // namespace

Command add_replay_command(CLI::App& app) {
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* sub = app.add_subcommand(
      "replay", "Send a recording's lidar UDP payloads to HOST:PORT with their recorded timing");
  sub->add_option("FILE", args->file, "pcap, pcapng or raw 1206-byte payload file")->required();
  sub->add_option("--to", args->to, "Destination HOST:PORT or [IPV6]:PORT")->required();
  sub->add_option("--speed", args->speed, "Time scale: 2 sends twice as fast")
      ->check(finite_in(1e-3, 1e3))
      ->capture_default_str();
  auto* loop = sub->add_flag("--loop", args->loop, "Repeat until SIGINT or SIGTERM");
  sub->add_option("--loops", args->loops, "Number of passes (time continues across passes)")
      ->check(CLI::Range(1U, 1000000U))
      ->excludes(loop);
  sub->add_option("--from-port", args->from_port, "Local source port (default: any)")
      ->check(CLI::Range(1U, 65535U));
  sub->add_option("--port", args->port, "UDP destination port of the lidar data in the recording")
      ->check(CLI::Range(1U, 65535U))
      ->capture_default_str();
  sub->add_flag("--all-udp", args->all_udp, "Replay every UDP datagram, whatever its port");
  return [args]() { return run_replay(*args); };
}

}  // namespace lidarwx::cli
