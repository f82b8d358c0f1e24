// lidarwx::PacketSource over a non-blocking UDP socket (Linux): batched receive with
// recvmmsg into a fixed ring of buffers allocated at open(), nothing allocated afterwards.
#pragma once

#include <netinet/in.h>
#include <sys/socket.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "lidarwx/cyclic_io.hpp"

namespace lidarwx::host {

struct UdpSourceConfig {
  /// Local address to bind: an IPv4 or IPv6 literal ("0.0.0.0", "::", "192.168.1.77").
  std::string bind_address = "0.0.0.0";
  std::uint16_t port = 2368;  ///< 0: the kernel picks one (see UdpPacketSource::port())
  /// Only datagrams from this sender address are delivered (empty: any sender). An IPv4
  /// filter also matches the IPv4-mapped form on an IPv6 socket.
  std::string source_address;
  std::size_t min_size = 1;        ///< shorter datagrams are dropped and counted
  std::size_t ring_slots = 64;     ///< datagrams per recvmmsg batch
  std::size_t slot_size = 2048;    ///< longest datagram a slot holds (longer: dropped)
  int receive_buffer_bytes = 0;    ///< SO_RCVBUF; 0 leaves the system default
  /// Receive times from the kernel's per-datagram stamp (SO_TIMESTAMPNS, moved onto
  /// CLOCK_MONOTONIC); false: CLOCK_MONOTONIC read once after each batch. The kernel turns
  /// stamping on with deferred work when the first socket of the system asks for it:
  /// datagrams in the first milliseconds after open() may carry their read time instead.
  bool kernel_timestamps = true;
};

/// Monotonic counters (they never wrap in practice: 64 bit).
struct UdpSourceCounters {
  std::uint64_t received = 0;          ///< datagrams handed to the caller
  std::uint64_t dropped_oversize = 0;  ///< longer than the caller's capacity or a slot
  std::uint64_t dropped_short = 0;     ///< shorter than min_size
  std::uint64_t filtered_source = 0;   ///< from another sender than source_address
  std::uint64_t recv_errors = 0;       ///< recvmmsg failures other than "nothing pending"
  std::uint64_t batches = 0;           ///< recvmmsg calls that returned datagrams
  int last_errno = 0;                  ///< errno of the last receive error
};

class UdpPacketSource final : public PacketSource {
 public:
  /// Opens and binds the socket. On failure returns nullptr and sets *error.
  static std::unique_ptr<UdpPacketSource> open(const UdpSourceConfig& config, std::string* error);
  ~UdpPacketSource();
  UdpPacketSource(const UdpPacketSource&) = delete;
  UdpPacketSource& operator=(const UdpPacketSource&) = delete;

  /// Next pending datagram; fills the ring with one recvmmsg when it is empty. Never blocks.
  bool poll(std::uint8_t* buffer, std::size_t capacity, std::size_t& size,
            MonotonicUs& receive_time_us) override;

  /// Once a recvmmsg returns fewer datagrams than the ring holds, the socket was empty:
  /// poll() then answers false without another system call until begin_wakeup(). An
  /// executive that waits on fd() calls it at every wake-up (a datagram that came in
  /// between makes the fd readable again), saving one empty recvmmsg per wake-up. Without
  /// it, poll() keeps trying the socket as before.
  void begin_wakeup() { drained_ = false; stop_when_drained_ = true; }

  int fd() const { return fd_; }               ///< for poll/epoll in the executive
  std::uint16_t port() const { return port_; }  ///< the bound port
  const UdpSourceCounters& counters() const { return counters_; }
  const UdpSourceConfig& config() const { return config_; }

 private:
  explicit UdpPacketSource(const UdpSourceConfig& config);
  bool fill();
  bool from_wanted_source(const sockaddr_storage& from) const;

  UdpSourceConfig config_;
  int fd_ = -1;
  int family_ = AF_INET;
  std::uint16_t port_ = 0;
  bool filter_ = false;
  in6_addr filter_v6_{};   // the filter in the socket's family (IPv4-mapped on IPv6)
  in_addr filter_v4_{};
  std::vector<std::uint8_t> storage_;
  std::vector<mmsghdr> messages_;
  std::vector<iovec> iovecs_;
  std::vector<sockaddr_storage> addresses_;
  std::vector<std::uint8_t> controls_;
  std::vector<MonotonicUs> times_;
  std::size_t pending_ = 0;  // messages in the ring from the last batch
  std::size_t next_ = 0;     // next one to hand out
  bool drained_ = false;            // the last batch was short: the socket was empty
  bool stop_when_drained_ = false;  // set by begin_wakeup()
  UdpSourceCounters counters_{};
};

}  // namespace lidarwx::host
