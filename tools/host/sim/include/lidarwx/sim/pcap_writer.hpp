// Writes UDP payloads as a classic pcap file (Ethernet, IPv4, UDP), the format every
// lidar tool reads. Output goes to PATH.partial and is renamed to PATH by commit(), so a
// failed run never leaves a partial file behind.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace lidarwx::sim {

class PcapWriter {
 public:
  PcapWriter() = default;
  PcapWriter(const PcapWriter&) = delete;
  PcapWriter& operator=(const PcapWriter&) = delete;
  ~PcapWriter();  ///< removes the partial file unless commit() succeeded

  /// False with *error = "PATH: reason" when the file cannot be created.
  bool open(const std::string& path, std::string* error);
  /// One datagram from the sensor (192.168.1.201:2368) to broadcast:2368 at time_s.
  bool write(const std::uint8_t* payload, std::size_t size, double time_s,
             std::uint16_t port = 2368);
  /// Flushes, closes and renames into place; false with *error on failure.
  bool commit(std::string* error);

 private:
  std::FILE* file_ = nullptr;
  /// stdio buffer: a few large writes instead of one system call per 4 KiB.
  std::vector<char> buffer_;
  std::vector<std::uint8_t> frame_;  ///< one record, reused: no allocation per packet
  std::string path_;
  std::string partial_;
  bool failed_ = false;
};

}  // namespace lidarwx::sim
