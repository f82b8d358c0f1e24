// SocketCanSink against the real kernel CAN stack, inside the QEMU VM (vcan0 up, the
// sch_plug module loaded): run by tools/scripts/vm/run-vcan-test.sh, linked statically.
//  1. frames sent by the sink arrive at a second raw socket with their IDs and data;
//  2. invalid frames fail without reaching the bus;
//  3. error messages (bus-off, restarted, error passive) are counted, data frames are not;
//  4. a full queue gives busy, never a blocked call: ENOBUFS from a full qdisc (a "plug"
//     qdisc holds the frames like a controller whose mailboxes are full), EAGAIN from a
//     full socket send buffer; the frames reported busy never reach the bus;
//  5. a downed interface gives failed.
// Exit 0 when every check passed.
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <linux/netlink.h>
#include <linux/pkt_sched.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "lidarwx/linux/clock.hpp"
#include "lidarwx/linux/socketcan_sink.hpp"

namespace {

using lidarwx::CanFrame;
using lidarwx::CanSendResult;
using lidarwx::host::SocketCanConfig;
using lidarwx::host::SocketCanSink;

int failures = 0;

void check(const char* name, bool ok, const std::string& detail = "") {
  std::printf("%s %s%s%s\n", ok ? "ok  " : "FAIL", name, ok || detail.empty() ? "" : ": ",
              ok ? "" : detail.c_str());
  failures += ok ? 0 : 1;
}

int raw_socket(const char* ifname) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  sockaddr_can a{};
  a.can_family = AF_CAN;
  a.can_ifindex = static_cast<int>(::if_nametoindex(ifname));
  const int big = 1 << 20;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    std::printf("raw socket on %s: %s\n", ifname, std::strerror(errno));
    return -1;
  }
  return fd;
}

/// Every frame the reader can get within timeout_ms of silence.
std::vector<can_frame> read_all(int fd, int timeout_ms) {
  std::vector<can_frame> out;
  pollfd p{fd, POLLIN, 0};
  while (::poll(&p, 1, timeout_ms) == 1) {
    can_frame f{};
    if (::recv(fd, &f, sizeof f, MSG_DONTWAIT) == static_cast<ssize_t>(sizeof f)) {
      out.push_back(f);
    }
  }
  return out;
}

CanFrame make(std::uint32_t id, bool extended, std::uint8_t dlc, std::uint8_t seed) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.dlc = dlc;
  for (std::uint8_t i = 0; i < dlc; ++i) {
    f.data[i] = static_cast<std::uint8_t>(seed + 17 * i);
  }
  return f;
}

bool same(const CanFrame& sent, const can_frame& got) {
  const canid_t id = sent.id | (sent.extended ? CAN_EFF_FLAG : 0U);
  return got.can_id == id && got.len == sent.dlc &&
         std::memcmp(got.data, sent.data.data(), sent.dlc) == 0;
}

/// tc qdisc add|change dev IF root handle 1: plug ... (rtnetlink, no tc binary needed).
bool plug(const char* ifname, bool create, int action, std::uint32_t limit) {
  const int fd = ::socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE);
  if (fd < 0) {
    return false;
  }
  alignas(NLMSG_ALIGNTO) char buf[512] = {};
  auto* n = reinterpret_cast<nlmsghdr*>(buf);
  n->nlmsg_len = NLMSG_LENGTH(sizeof(tcmsg));
  n->nlmsg_type = RTM_NEWQDISC;
  n->nlmsg_flags = static_cast<__u16>(NLM_F_REQUEST | NLM_F_ACK |
                                      (create ? NLM_F_CREATE | NLM_F_EXCL : 0));
  auto* t = reinterpret_cast<tcmsg*>(NLMSG_DATA(n));
  t->tcm_family = AF_UNSPEC;
  t->tcm_ifindex = static_cast<int>(::if_nametoindex(ifname));
  t->tcm_parent = TC_H_ROOT;
  t->tcm_handle = 0x10000U;  // 1:0
  auto add = [n](unsigned short type, const void* data, std::size_t len) {
    auto* a = reinterpret_cast<rtattr*>(reinterpret_cast<char*>(n) + NLMSG_ALIGN(n->nlmsg_len));
    a->rta_type = type;
    a->rta_len = static_cast<unsigned short>(RTA_LENGTH(len));
    std::memcpy(RTA_DATA(a), data, len);
    n->nlmsg_len = NLMSG_ALIGN(n->nlmsg_len) + RTA_ALIGN(a->rta_len);
  };
  add(TCA_KIND, "plug", 5);
  tc_plug_qopt opt{};
  opt.action = action;
  opt.limit = limit;
  add(TCA_OPTIONS, &opt, sizeof opt);
  sockaddr_nl kernel{};
  kernel.nl_family = AF_NETLINK;
  bool ok = ::sendto(fd, buf, n->nlmsg_len, 0, reinterpret_cast<sockaddr*>(&kernel),
                     sizeof kernel) == static_cast<ssize_t>(n->nlmsg_len);
  char reply[1024];
  const ssize_t got = ok ? ::recv(fd, reply, sizeof reply, 0) : -1;
  ok = false;
  if (got >= static_cast<ssize_t>(NLMSG_LENGTH(sizeof(nlmsgerr)))) {
    auto* r = reinterpret_cast<nlmsghdr*>(reply);
    const int err = reinterpret_cast<nlmsgerr*>(NLMSG_DATA(r))->error;
    ok = r->nlmsg_type == NLMSG_ERROR && err == 0;
    if (!ok) {
      std::printf("rtnetlink plug (action %d): %s\n", action, std::strerror(-err));
    }
  }
  ::close(fd);
  return ok;
}

bool set_up(const char* ifname, bool up) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ifreq r{};
  std::strncpy(r.ifr_name, ifname, IFNAMSIZ - 1);
  bool ok = ::ioctl(fd, SIOCGIFFLAGS, &r) == 0;
  r.ifr_flags = static_cast<short>(up ? (r.ifr_flags | IFF_UP) : (r.ifr_flags & ~IFF_UP));
  ok = ok && ::ioctl(fd, SIOCSIFFLAGS, &r) == 0;
  ::close(fd);
  return ok;
}

struct Flood {
  unsigned queued = 0, busy = 0, failed = 0;
  std::int64_t max_call_us = 0, total_us = 0;
};

Flood flood(SocketCanSink& sink, unsigned count) {
  Flood f;
  const std::int64_t start = lidarwx::host::monotonic_now_us();
  for (unsigned i = 0; i < count; ++i) {
    const std::int64_t t0 = lidarwx::host::monotonic_now_us();
    const CanSendResult r = sink.send(make(0x300, false, 8, static_cast<std::uint8_t>(i)));
    const std::int64_t took = lidarwx::host::monotonic_now_us() - t0;
    f.max_call_us = took > f.max_call_us ? took : f.max_call_us;
    f.queued += r == CanSendResult::queued;
    f.busy += r == CanSendResult::busy;
    f.failed += r == CanSendResult::failed;
  }
  f.total_us = lidarwx::host::monotonic_now_us() - start;
  std::printf("     flood of %u: %u queued, %u busy, %u failed; longest call %lld us, all %lld us\n",
              count, f.queued, f.busy, f.failed, static_cast<long long>(f.max_call_us),
              static_cast<long long>(f.total_us));
  return f;
}

}  // namespace

int main() {
  const char* kIf = "vcan0";
  std::string error;

  // 0. open() errors on a kernel with CAN
  SocketCanConfig config;
  config.interface = "lo";
  check("open(lo) is rejected as not a CAN interface",
        !SocketCanSink::open(config, &error) && error.find("not a CAN interface") != std::string::npos,
        error);
  config.interface = "nocan7";
  error.clear();
  check("open(nocan7) names the missing interface",
        !SocketCanSink::open(config, &error) && error.find("'nocan7' does not exist") != std::string::npos,
        error);

  config.interface = kIf;
  auto sink = SocketCanSink::open(config, &error);
  check("open(vcan0)", sink != nullptr, error);
  const int reader = raw_socket(kIf);
  check("reader socket", reader >= 0);
  if (!sink || reader < 0) {
    return 1;
  }

  // 1. frames arrive with their identifiers and data
  std::vector<CanFrame> sent = {
      make(0x5A0, false, 8, 0x00), make(0x18FEF1FE, true, 3, 0xAB), make(0x000, false, 0, 0),
      make(0x7FF, false, 1, 0xFF), make(0x1FFFFFFF, true, 8, 0x10), make(0x42, true, 2, 1)};
  for (std::uint8_t i = 0; i < 100; ++i) {
    sent.push_back(make(0x100U + i, (i & 1U) != 0, static_cast<std::uint8_t>(i % 9), i));
  }
  unsigned queued = 0;
  for (const CanFrame& f : sent) {
    queued += sink->send(f) == CanSendResult::queued;
  }
  check("every valid frame queued", queued == sent.size(), std::to_string(queued));
  std::vector<can_frame> got = read_all(reader, 200);
  bool all_same = got.size() == sent.size();
  for (std::size_t i = 0; all_same && i < sent.size(); ++i) {
    all_same = same(sent[i], got[i]);
  }
  check("the reader gets every frame in order with its ID (EFF flag), length and data",
        all_same, std::to_string(got.size()) + " of " + std::to_string(sent.size()));

  // 2. invalid frames fail and never reach the bus
  CanFrame bad = make(0x800, false, 1, 0);  // 12 bits on an 11-bit ID
  CanFrame too_long = make(0x123, false, 8, 0);
  too_long.dlc = 9;
  check("invalid frames fail",
        sink->send(bad) == CanSendResult::failed && sink->send(too_long) == CanSendResult::failed);
  check("... and are not sent", read_all(reader, 100).empty());

  // 3. error messages: injected by another raw socket, they reach sockets whose
  //    CAN_RAW_ERR_FILTER asks for them
  auto inject = [reader](canid_t cls, std::uint8_t data1) {
    can_frame e{};
    e.can_id = CAN_ERR_FLAG | cls;
    e.len = CAN_ERR_DLC;
    e.data[1] = data1;
    return ::write(reader, &e, sizeof e) == static_cast<ssize_t>(sizeof e);
  };
  check("no error message before any is sent", sink->poll_errors() == 0);
  const bool injected = inject(CAN_ERR_BUSOFF, 0);
  check("inject a bus-off error message", injected, std::strerror(errno));
  ::usleep(20000);
  check("poll_errors counts it", sink->poll_errors() == 1);
  check("... as bus-off", sink->counters().bus_off == 1 && sink->bus_off_now());
  inject(CAN_ERR_RESTARTED, 0);
  inject(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
  ::usleep(20000);
  check("restarted and error-passive messages counted",
        sink->poll_errors() == 2 && sink->counters().restarted == 1 && !sink->bus_off_now() &&
            sink->counters().error_passive == 1 && sink->counters().error_frames == 3);
  const int other = raw_socket(kIf);
  can_frame data{};
  data.can_id = 0x321;
  data.len = 1;
  for (int i = 0; i < 5; ++i) {
    [[maybe_unused]] ssize_t w = ::write(other, &data, sizeof data);
  }
  ::usleep(20000);
  check("data frames on the bus are not error messages", sink->poll_errors() == 0);
  read_all(reader, 50);  // drop what the reader saw of the above

  // 4a. ENOBUFS: a plug qdisc holding 10 frames (160 bytes), then dropping
  const bool plugged = plug(kIf, true, TCQ_PLUG_BUFFER, 10 * CAN_MTU);
  check("plug qdisc on vcan0", plugged);
  const std::uint64_t busy_before = sink->counters().busy;
  Flood f = flood(*sink, 1000);
  check("full qdisc: the first 10 frames queued, the rest busy",
        f.queued == 10 && f.busy == 990 && f.failed == 0,
        std::to_string(f.queued) + " queued " + std::to_string(f.busy) + " busy");
  check("... reported as ENOBUFS and counted",
        sink->counters().last_errno == ENOBUFS && sink->counters().busy - busy_before == 990,
        std::strerror(sink->counters().last_errno));
  check("... no call blocks (longest < 20 ms)", f.max_call_us < 20000,
        std::to_string(f.max_call_us) + " us");
  got = read_all(reader, 200);
  check("only the queued frames reach the bus", got.size() == f.queued,
        std::to_string(got.size()));
  check("after the release frames are queued again",
        plug(kIf, false, TCQ_PLUG_RELEASE_INDEFINITE, 0) &&
            sink->send(make(0x301, false, 1, 1)) == CanSendResult::queued);
  read_all(reader, 50);

  // 4b. EAGAIN: a large plug, a sender with the smallest send buffer
  SocketCanConfig small = config;
  small.send_buffer_bytes = 1;  // the kernel rounds it up to its minimum
  auto tight = SocketCanSink::open(small, &error);
  check("open with a small send buffer", tight != nullptr, error);
  if (tight && plug(kIf, false, TCQ_PLUG_LIMIT, 1U << 20) &&
      plug(kIf, false, TCQ_PLUG_BUFFER, 0)) {
    f = flood(*tight, 200);
    check("full send buffer: a few queued, then busy with EAGAIN",
          f.queued > 0 && f.queued < 100 && f.busy == 200 - f.queued &&
              tight->counters().last_errno == EAGAIN,
          std::to_string(f.queued) + " queued, " + std::strerror(tight->counters().last_errno));
    check("... no call blocks (longest < 20 ms)", f.max_call_us < 20000,
          std::to_string(f.max_call_us) + " us");
    plug(kIf, false, TCQ_PLUG_RELEASE_INDEFINITE, 0);
    ::usleep(20000);
    check("... and after the release it sends again",
          tight->send(make(0x302, false, 1, 1)) == CanSendResult::queued);
  } else {
    check("plug limit and buffer changes", false);
  }
  read_all(reader, 50);

  // 5. interface down
  check("ip link set vcan0 down", set_up(kIf, false));
  const CanSendResult down = sink->send(make(0x303, false, 1, 1));
  check("a downed interface fails the send (ENETDOWN)",
        down == CanSendResult::failed && sink->counters().last_errno == ENETDOWN,
        std::strerror(sink->counters().last_errno));
  set_up(kIf, true);

  std::printf("socketcan_sink_check: %d failed\n", failures);
  return failures == 0 ? 0 : 1;
}
