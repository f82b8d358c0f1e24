// lidarwx::CanSink on a Linux SocketCAN raw socket (can0, vcan0, ...), non-blocking.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "lidarwx/can_frame.hpp"
#include "lidarwx/cyclic_io.hpp"

namespace lidarwx::host {

struct SocketCanConfig {
  std::string interface = "can0";
  /// Receive error messages (CAN_RAW_ERR_FILTER) to count them with poll_errors().
  bool receive_errors = true;
  std::uint32_t error_mask = 0x1FFFFFFFU;  ///< can_err_mask_t: CAN_ERR_MASK = every class
  int send_buffer_bytes = 0;               ///< SO_SNDBUF; 0 leaves the default
};

struct SocketCanCounters {
  std::uint64_t queued = 0;          ///< frames accepted by the kernel
  std::uint64_t busy = 0;            ///< ENOBUFS / EAGAIN: queue full, nothing sent
  std::uint64_t failed = 0;          ///< any other error, or a frame that is not valid
  std::uint64_t error_frames = 0;    ///< error messages received (CAN_ERR_FLAG)
  std::uint64_t bus_off = 0;         ///< ... of them with CAN_ERR_BUSOFF
  std::uint64_t error_passive = 0;   ///< ... controller problem: RX or TX passive
  std::uint64_t restarted = 0;       ///< ... CAN_ERR_RESTARTED (controller back on the bus)
  int last_errno = 0;                ///< errno of the last busy or failed send
};

class SocketCanSink final : public CanSink {
 public:
  /// Opens a raw CAN socket bound to config.interface. On failure returns nullptr and sets
  /// *error to a sentence naming the interface and the reason (no such interface, not a CAN
  /// interface, SocketCAN not supported by the kernel).
  static std::unique_ptr<SocketCanSink> open(const SocketCanConfig& config, std::string* error);
  ~SocketCanSink();
  SocketCanSink(const SocketCanSink&) = delete;
  SocketCanSink& operator=(const SocketCanSink&) = delete;

  /// One write of a struct can_frame; never blocks.
  CanSendResult send(const CanFrame& frame) override;

  /// Reads every pending error message without blocking and counts it. Returns how many.
  unsigned poll_errors();
  /// True after a bus-off error message until a "restarted" one.
  bool bus_off_now() const { return bus_off_now_; }
  /// True while the output is failing: bus-off, or from a failed send (an error other than
  /// a full queue, e.g. ENETDOWN) until the next queued one.
  bool failing() const { return bus_off_now_ || send_failing_; }

  int fd() const { return fd_; }
  const SocketCanCounters& counters() const { return counters_; }
  const std::string& interface() const { return interface_; }

 private:
  SocketCanSink() = default;
  int fd_ = -1;
  std::string interface_;
  bool bus_off_now_ = false;
  bool send_failing_ = false;
  SocketCanCounters counters_{};
};

}  // namespace lidarwx::host
