#include "lidarwx/linux/udp_packet_source.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "lidarwx/linux/clock.hpp"

namespace lidarwx::host {
namespace {

constexpr std::size_t kControlBytes = 64;  // one SCM_TIMESTAMPNS (CMSG_SPACE(16) = 32)

std::string errno_text(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

}  // namespace

UdpPacketSource::UdpPacketSource(const UdpSourceConfig& config) : config_(config) {}

UdpPacketSource::~UdpPacketSource() {
  if (fd_ >= 0) {
    ::close(fd_);
  }
}

std::unique_ptr<UdpPacketSource> UdpPacketSource::open(const UdpSourceConfig& config,
                                                       std::string* error) {
  if (config.ring_slots == 0 || config.slot_size == 0) {
    *error = "UDP source: ring_slots and slot_size must be positive";
    return nullptr;
  }
  if (config.min_size > config.slot_size) {
    *error = "UDP source: min_size is larger than slot_size";
    return nullptr;
  }
  std::unique_ptr<UdpPacketSource> self(new UdpPacketSource(config));

  sockaddr_storage local{};
  socklen_t local_len = 0;
  in_addr v4{};
  in6_addr v6{};
  if (::inet_pton(AF_INET, config.bind_address.c_str(), &v4) == 1) {
    self->family_ = AF_INET;
    auto* sin = reinterpret_cast<sockaddr_in*>(&local);
    sin->sin_family = AF_INET;
    sin->sin_port = htons(config.port);
    sin->sin_addr = v4;
    local_len = sizeof(sockaddr_in);
  } else if (::inet_pton(AF_INET6, config.bind_address.c_str(), &v6) == 1) {
    self->family_ = AF_INET6;
    auto* sin6 = reinterpret_cast<sockaddr_in6*>(&local);
    sin6->sin6_family = AF_INET6;
    sin6->sin6_port = htons(config.port);
    sin6->sin6_addr = v6;
    local_len = sizeof(sockaddr_in6);
  } else {
    *error = "UDP source: bind address '" + config.bind_address +
             "' is not an IPv4 or IPv6 address";
    return nullptr;
  }

  if (!config.source_address.empty()) {
    self->filter_ = true;
    if (::inet_pton(AF_INET, config.source_address.c_str(), &v4) == 1) {
      self->filter_v4_ = v4;
      // The same sender as seen on a dual-stack IPv6 socket: ::ffff:a.b.c.d
      std::memset(&self->filter_v6_, 0, sizeof(in6_addr));
      self->filter_v6_.s6_addr[10] = 0xFF;
      self->filter_v6_.s6_addr[11] = 0xFF;
      std::memcpy(&self->filter_v6_.s6_addr[12], &v4, 4);
    } else if (::inet_pton(AF_INET6, config.source_address.c_str(), &v6) == 1) {
      if (self->family_ == AF_INET) {
        *error = "UDP source: IPv6 source filter '" + config.source_address +
                 "' on an IPv4 socket";
        return nullptr;
      }
      self->filter_v6_ = v6;
      self->filter_v4_.s_addr = 0;  // never matches: the socket is IPv6
    } else {
      *error = "UDP source: source address '" + config.source_address +
               "' is not an IPv4 or IPv6 address";
      return nullptr;
    }
  }

  self->fd_ = ::socket(self->family_, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (self->fd_ < 0) {
    *error = "UDP source: " + errno_text("socket");
    return nullptr;
  }
  if (self->family_ == AF_INET6) {
    const int off = 0;  // dual stack: "::" also receives IPv4 senders
    ::setsockopt(self->fd_, IPPROTO_IPV6, IPV6_V6ONLY, &off, sizeof off);
  }
  if (config.receive_buffer_bytes > 0 &&
      ::setsockopt(self->fd_, SOL_SOCKET, SO_RCVBUF, &config.receive_buffer_bytes,
                   sizeof config.receive_buffer_bytes) != 0) {
    *error = "UDP source: " + errno_text("setsockopt(SO_RCVBUF)");
    return nullptr;
  }
  if (config.kernel_timestamps) {
    const int on = 1;
    if (::setsockopt(self->fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) != 0) {
      *error = "UDP source: " + errno_text("setsockopt(SO_TIMESTAMPNS)");
      return nullptr;
    }
  }
  if (::bind(self->fd_, reinterpret_cast<const sockaddr*>(&local), local_len) != 0) {
    *error = "UDP source: bind " + config.bind_address + " port " + std::to_string(config.port) +
             ": " + std::strerror(errno);
    return nullptr;
  }
  sockaddr_storage bound{};
  socklen_t bound_len = sizeof bound;
  if (::getsockname(self->fd_, reinterpret_cast<sockaddr*>(&bound), &bound_len) != 0) {
    *error = "UDP source: " + errno_text("getsockname");
    return nullptr;
  }
  self->port_ = self->family_ == AF_INET
                    ? ntohs(reinterpret_cast<const sockaddr_in*>(&bound)->sin_port)
                    : ntohs(reinterpret_cast<const sockaddr_in6*>(&bound)->sin6_port);

  // The ring: every buffer allocated here, once.
  const std::size_t n = config.ring_slots;
  self->storage_.assign(n * config.slot_size, 0);
  self->messages_.assign(n, mmsghdr{});
  self->iovecs_.assign(n, iovec{});
  self->addresses_.assign(n, sockaddr_storage{});
  self->controls_.assign(n * kControlBytes, 0);
  self->times_.assign(n, 0);
  return self;
}

bool UdpPacketSource::fill() {
  const std::size_t n = config_.ring_slots;
  for (std::size_t i = 0; i < n; ++i) {
    iovecs_[i].iov_base = storage_.data() + i * config_.slot_size;
    iovecs_[i].iov_len = config_.slot_size;
    msghdr& h = messages_[i].msg_hdr;
    h.msg_name = &addresses_[i];
    h.msg_namelen = sizeof(sockaddr_storage);
    h.msg_iov = &iovecs_[i];
    h.msg_iovlen = 1;
    h.msg_control = config_.kernel_timestamps ? controls_.data() + i * kControlBytes : nullptr;
    h.msg_controllen = config_.kernel_timestamps ? kControlBytes : 0;
    h.msg_flags = 0;
    messages_[i].msg_len = 0;
  }
  const int got = ::recvmmsg(fd_, messages_.data(), static_cast<unsigned>(n), MSG_DONTWAIT,
                             nullptr);
  if (got <= 0) {
    drained_ = true;
    if (got < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
      ++counters_.recv_errors;
      counters_.last_errno = errno;
    }
    return false;
  }
  // One clock pair per batch; each datagram's kernel stamp (CLOCK_REALTIME) becomes an age.
  const std::int64_t mono = clock_now_us(CLOCK_MONOTONIC);
  const std::int64_t real = config_.kernel_timestamps ? clock_now_us(CLOCK_REALTIME) : 0;
  for (int i = 0; i < got; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    times_[k] = mono;
    if (!config_.kernel_timestamps) {
      continue;
    }
    msghdr& h = messages_[k].msg_hdr;
    for (cmsghdr* c = CMSG_FIRSTHDR(&h); c != nullptr; c = CMSG_NXTHDR(&h, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        std::int64_t age = real - to_us(ts);
        age = age < 0 ? 0 : age;  // a realtime step backwards: no better estimate than now
        times_[k] = mono - age;
      }
    }
  }
  ++counters_.batches;
  pending_ = static_cast<std::size_t>(got);
  next_ = 0;
  drained_ = pending_ < n;
  return true;
}

bool UdpPacketSource::from_wanted_source(const sockaddr_storage& from) const {
  if (!filter_) {
    return true;
  }
  if (from.ss_family == AF_INET) {
    return reinterpret_cast<const sockaddr_in*>(&from)->sin_addr.s_addr == filter_v4_.s_addr;
  }
  if (from.ss_family == AF_INET6) {
    return std::memcmp(&reinterpret_cast<const sockaddr_in6*>(&from)->sin6_addr, &filter_v6_,
                       sizeof(in6_addr)) == 0;
  }
  return false;
}

bool UdpPacketSource::poll(std::uint8_t* buffer, std::size_t capacity, std::size_t& size,
                           MonotonicUs& receive_time_us) {
  for (;;) {
    if (next_ == pending_ && ((drained_ && stop_when_drained_) || !fill())) {
      return false;
    }
    const std::size_t k = next_++;
    const mmsghdr& m = messages_[k];
    if (!from_wanted_source(addresses_[k])) {
      ++counters_.filtered_source;
      continue;
    }
    const std::size_t length = m.msg_len;
    if ((m.msg_hdr.msg_flags & MSG_TRUNC) != 0 || length > capacity) {
      ++counters_.dropped_oversize;  // never handed out cut short
      continue;
    }
    if (length < config_.min_size) {
      ++counters_.dropped_short;
      continue;
    }
    std::memcpy(buffer, storage_.data() + k * config_.slot_size, length);
    size = length;
    receive_time_us = times_[k];
    ++counters_.received;
    return true;
  }
}

}  // namespace lidarwx::host
