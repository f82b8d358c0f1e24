#include "lidarwx/sim/pcap_writer.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <vector>

namespace lidarwx::sim {
namespace {

void put_le32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_le16(std::vector<std::uint8_t>& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v & 0xFFU));
  b.push_back(static_cast<std::uint8_t>(v >> 8U));
}
void put_be16(std::vector<std::uint8_t>& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v >> 8U));
  b.push_back(static_cast<std::uint8_t>(v & 0xFFU));
}

std::uint16_t ipv4_checksum(const std::uint8_t* header) {
  std::uint32_t sum = 0;
  for (int i = 0; i < 20; i += 2) {
    sum += static_cast<std::uint32_t>((header[i] << 8) | header[i + 1]);
  }
  while (sum >> 16U) sum = (sum & 0xFFFFU) + (sum >> 16U);
  return static_cast<std::uint16_t>(~sum & 0xFFFFU);
}

}  // namespace

PcapWriter::~PcapWriter() {
  if (file_ != nullptr) {
    std::fclose(file_);
    std::remove(partial_.c_str());
  }
}

bool PcapWriter::open(const std::string& path, std::string* error) {
  path_ = path;
  partial_ = path + ".partial";
  file_ = std::fopen(partial_.c_str(), "wb");
  if (file_ == nullptr) {
    *error = path + ": " + std::strerror(errno);
    return false;
  }
  buffer_.resize(std::size_t{1} << 18U);
  std::setvbuf(file_, buffer_.data(), _IOFBF, buffer_.size());
  std::vector<std::uint8_t> h;
  put_le32(h, 0xA1B2C3D4U);  // microsecond timestamps
  put_le16(h, 2);
  put_le16(h, 4);
  put_le32(h, 0);       // thiszone
  put_le32(h, 0);       // sigfigs
  put_le32(h, 65535);   // snaplen
  put_le32(h, 1);       // LINKTYPE_ETHERNET
  failed_ = std::fwrite(h.data(), 1, h.size(), file_) != h.size();
  return !failed_;
}

bool PcapWriter::write(const std::uint8_t* payload, std::size_t size, double time_s,
                       std::uint16_t port) {
  if (file_ == nullptr || failed_) {
    return false;
  }
  std::vector<std::uint8_t>& f = frame_;
  f.clear();
  f.reserve(16 + 42 + size);
  const double whole = std::floor(time_s);
  auto sec = static_cast<std::uint32_t>(whole);
  auto usec = static_cast<std::uint32_t>(std::llround((time_s - whole) * 1e6));
  if (usec >= 1000000U) {
    ++sec;
    usec -= 1000000U;
  }
  const auto frame_len = static_cast<std::uint32_t>(42 + size);
  put_le32(f, sec);
  put_le32(f, usec);
  put_le32(f, frame_len);
  put_le32(f, frame_len);
  // Ethernet: broadcast destination, a Velodyne-style source address, IPv4.
  const std::uint8_t eth[14] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x60, 0x76,
                                0x88, 0x10, 0x20, 0x30, 0x08, 0x00};
  f.insert(f.end(), eth, eth + 14);
  const std::size_t ip_at = f.size();
  f.push_back(0x45);
  f.push_back(0x00);
  put_be16(f, static_cast<std::uint16_t>(20 + 8 + size));
  put_be16(f, 0);       // identification
  put_be16(f, 0x4000);  // don't fragment
  f.push_back(64);      // TTL
  f.push_back(17);      // UDP
  put_be16(f, 0);       // checksum, filled below
  const std::uint8_t addresses[8] = {192, 168, 1, 201, 255, 255, 255, 255};
  f.insert(f.end(), addresses, addresses + 8);
  const std::uint16_t checksum = ipv4_checksum(f.data() + ip_at);
  f[ip_at + 10] = static_cast<std::uint8_t>(checksum >> 8U);
  f[ip_at + 11] = static_cast<std::uint8_t>(checksum & 0xFFU);
  put_be16(f, port);
  put_be16(f, port);
  put_be16(f, static_cast<std::uint16_t>(8 + size));
  put_be16(f, 0);  // UDP checksum optional on IPv4, as the sensor sends it
  f.insert(f.end(), payload, payload + size);
  failed_ = std::fwrite(f.data(), 1, f.size(), file_) != f.size();
  return !failed_;
}

bool PcapWriter::commit(std::string* error) {
  if (file_ == nullptr) {
    *error = path_ + ": not open";
    return false;
  }
  const bool write_failed = failed_ || std::fflush(file_) != 0;
  const int saved = errno;
  const bool close_failed = std::fclose(file_) != 0;
  file_ = nullptr;
  if (write_failed || close_failed) {
    *error = path_ + ": " + std::strerror(saved != 0 ? saved : EIO);
    std::remove(partial_.c_str());
    return false;
  }
  if (std::rename(partial_.c_str(), path_.c_str()) != 0) {
    *error = path_ + ": " + std::strerror(errno);
    std::remove(partial_.c_str());
    return false;
  }
  return true;
}

}  // namespace lidarwx::sim
