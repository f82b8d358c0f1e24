// Host-side reading of recordings: pcap and pcapng through libpcap (Ethernet, 802.1Q,
// Linux cooked capture, raw IP; IPv4 and IPv6; UDP), and raw files of back-to-back
// 1206-byte VLP-16 payloads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace lidarwx::host {

struct CaptureOptions {
  std::uint16_t data_port = 2368;      ///< UDP destination port of data packets
  std::uint16_t position_port = 8308;  ///< also delivered, so position packets are counted
  bool all_udp = false;                ///< deliver UDP datagrams to any port (pcap only)
};

struct Datagram {
  const std::uint8_t* data = nullptr;  ///< valid until the next call of next()
  std::size_t size = 0;
  std::int64_t host_time_us = 0;  ///< capture time; lidarwx::kNoHostTime for raw files
  std::uint16_t dst_port = 0;
};

struct CaptureStats {
  std::uint64_t records = 0;    ///< link-layer frames (pcap) or payloads (raw) read
  std::uint64_t delivered = 0;  ///< UDP datagrams handed out
  std::uint64_t ignored = 0;    ///< other protocols, other ports, truncated or fragmented
  /// 1206-byte UDP payloads seen on ports other than the data port (a hint for --port).
  std::map<std::uint16_t, std::uint64_t> data_sized_on_other_ports;
};

/// Where the UDP payload of one captured link-layer frame lies.
struct UdpView {
  const std::uint8_t* payload = nullptr;
  std::size_t size = 0;
  std::uint16_t dst_port = 0;
};

/// True for the libpcap link types extract_udp() reads (a capture of another type is refused
/// at open with its name).
bool linktype_supported(int linktype);

/// Parses one captured frame of libpcap link type `linktype`. False if it is not a
/// complete, unfragmented UDP datagram.
bool extract_udp(const std::uint8_t* frame, std::size_t captured, int linktype, UdpView* out);

class CaptureReader {
 public:
  enum class Format { pcap, raw };

  /// Opens a recording. On failure returns nullptr and sets *error to "PATH: reason".
  static std::unique_ptr<CaptureReader> open(const std::string& path,
                                             const CaptureOptions& options, std::string* error);
  virtual ~CaptureReader() = default;

  /// Next datagram on the data or position port; false at the end or on a read error
  /// (then error() is not empty).
  virtual bool next(Datagram* out) = 0;

  Format format() const { return format_; }
  const CaptureStats& stats() const { return stats_; }
  const std::string& error() const { return error_; }

 protected:
  explicit CaptureReader(Format format) : format_(format) {}
  Format format_;
  CaptureStats stats_{};
  std::string error_;
};

/// A whole recording in memory, for tests and tools that replay it several times.
struct RecordedDatagram {
  std::vector<std::uint8_t> bytes;
  std::int64_t host_time_us = 0;
  std::uint16_t dst_port = 0;
};
/// Reads every datagram; false with *error set if the file cannot be read.
bool read_recording(const std::string& path, const CaptureOptions& options,
                    std::vector<RecordedDatagram>* out, std::string* error);

}  // namespace lidarwx::host
