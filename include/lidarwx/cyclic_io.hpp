// The two boundaries of the cyclic task: where lidar datagrams come from and where CAN frames
// go. The device library only sees these interfaces; platform code (platform/linux, or the
// firmware's Ethernet and CAN drivers) implements them. Both must be non-blocking.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lidarwx/can_frame.hpp"

namespace lidarwx {

/// Monotonic time in microseconds, supplied by the caller (the library reads no clock).
using MonotonicUs = std::int64_t;

/// A source of raw UDP payloads (one lidar datagram each).
class PacketSource {
 public:
  /// Copies the next pending datagram into buffer (capacity bytes) and returns true, with
  /// size its length and receive_time_us its host receive time on the caller's monotonic
  /// clock. A datagram longer than capacity must be dropped (and counted) by the source,
  /// never truncated. Returns false at once when nothing is pending: never blocks.
  virtual bool poll(std::uint8_t* buffer, std::size_t capacity, std::size_t& size,
                    MonotonicUs& receive_time_us) = 0;

 protected:
  ~PacketSource() = default;
};

/// Result of handing one frame to a CAN controller.
enum class [[nodiscard]] CanSendResult : std::uint8_t{
    queued = 0,  ///< accepted by the controller or driver queue
    busy,        ///< transmit buffer full (ENOBUFS, EAGAIN, no mailbox): retry in a later cycle
    failed,      ///< the frame is lost (bus-off, interface down): counted, not retried
};

/// A CAN transmitter. Must return at once.
class CanSink {
 public:
  virtual CanSendResult send(const CanFrame& frame) = 0;

 protected:
  ~CanSink() = default;
};

}  // namespace lidarwx
