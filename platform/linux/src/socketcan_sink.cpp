#include "lidarwx/linux/socketcan_sink.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace lidarwx::host {

SocketCanSink::~SocketCanSink() {
  if (fd_ >= 0) {
    ::close(fd_);
  }
}

std::unique_ptr<SocketCanSink> SocketCanSink::open(const SocketCanConfig& config,
                                                   std::string* error) {
  const std::string& name = config.interface;
  if (name.empty() || name.size() >= IFNAMSIZ) {
    *error = "CAN interface name '" + name + "' is empty or longer than " +
             std::to_string(IFNAMSIZ - 1) + " characters";
    return nullptr;
  }
  const unsigned index = ::if_nametoindex(name.c_str());
  if (index == 0) {
    *error = "CAN interface '" + name + "' does not exist (" + std::strerror(errno) +
             "); for a test: ip link add dev " + name + " type vcan && ip link set " + name +
             " up";
    return nullptr;
  }
  std::unique_ptr<SocketCanSink> self(new SocketCanSink());
  self->interface_ = name;
  self->fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (self->fd_ < 0) {
    const int e = errno;
    if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT) {
      *error = "SocketCAN is not supported by this kernel (socket(PF_CAN, SOCK_RAW, CAN_RAW): " +
               std::string(std::strerror(e)) + "); CONFIG_CAN and CONFIG_CAN_RAW are needed";
    } else {
      *error = "CAN interface '" + name + "': socket(PF_CAN): " + std::strerror(e);
    }
    return nullptr;
  }
  // This socket only sends: no data frames are received (an empty filter), so its receive
  // queue holds nothing but the error messages asked for below.
  if (::setsockopt(self->fd_, SOL_CAN_RAW, CAN_RAW_FILTER, nullptr, 0) != 0) {
    *error = "CAN interface '" + name + "': setsockopt(CAN_RAW_FILTER): " + std::strerror(errno);
    return nullptr;
  }
  if (config.receive_errors) {
    const can_err_mask_t mask = config.error_mask & CAN_ERR_MASK;
    if (::setsockopt(self->fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) != 0) {
      *error = "CAN interface '" + name + "': setsockopt(CAN_RAW_ERR_FILTER): " +
               std::strerror(errno);
      return nullptr;
    }
  }
  if (config.send_buffer_bytes > 0 &&
      ::setsockopt(self->fd_, SOL_SOCKET, SO_SNDBUF, &config.send_buffer_bytes,
                   sizeof config.send_buffer_bytes) != 0) {
    *error = "CAN interface '" + name + "': setsockopt(SO_SNDBUF): " + std::strerror(errno);
    return nullptr;
  }
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(index);
  if (::bind(self->fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const int e = errno;
    if (e == ENODEV) {
      *error = "interface '" + name + "' is not a CAN interface";
    } else {
      *error = "CAN interface '" + name + "': bind: " + std::strerror(e);
    }
    return nullptr;
  }
  return self;
}

CanSendResult SocketCanSink::send(const CanFrame& frame) {
  const std::uint32_t mask = frame.extended ? kCanExtendedIdMask : kCanStandardIdMask;
  if (frame.dlc > 8 || (frame.id & ~mask) != 0U) {
    ++counters_.failed;
    counters_.last_errno = EINVAL;
    return CanSendResult::failed;
  }
  can_frame out{};
  out.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0U);
  out.len = frame.dlc;
  std::memcpy(out.data, frame.data.data(), frame.dlc);
  const ssize_t n = ::send(fd_, &out, sizeof out, MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(sizeof out)) {
    ++counters_.queued;
    send_failing_ = false;
    return CanSendResult::queued;
  }
  const int e = n < 0 ? errno : EIO;
  counters_.last_errno = e;
  if (e == ENOBUFS || e == EAGAIN || e == EWOULDBLOCK || e == EINTR) {
    ++counters_.busy;
    return CanSendResult::busy;
  }
  ++counters_.failed;
  send_failing_ = true;
  return CanSendResult::failed;
}

unsigned SocketCanSink::poll_errors() {
  unsigned count = 0;
  for (;;) {
    can_frame in{};
    const ssize_t n = ::recv(fd_, &in, sizeof in, MSG_DONTWAIT);
    if (n < static_cast<ssize_t>(sizeof in)) {
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        return count;
      }
      if (n < 0) {
        return count;  // a socket error (e.g. the interface went away); sends will show it
      }
      continue;  // a short read: not a classic frame
    }
    if ((in.can_id & CAN_ERR_FLAG) == 0U) {
      continue;  // a data frame cannot arrive (empty filter); ignore if it did
    }
    ++count;
    ++counters_.error_frames;
    if ((in.can_id & CAN_ERR_BUSOFF) != 0U) {
      ++counters_.bus_off;
      bus_off_now_ = true;
    }
    if ((in.can_id & CAN_ERR_RESTARTED) != 0U) {
      ++counters_.restarted;
      bus_off_now_ = false;
    }
    if ((in.can_id & CAN_ERR_CRTL) != 0U &&
        (in.data[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0U) {
      ++counters_.error_passive;
    }
  }
}

}  // namespace lidarwx::host
