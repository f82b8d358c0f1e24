#include "lidarwx/linux/capture_reader.hpp"

#include <pcap/pcap.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "lidarwx/time_resolution.hpp"
#include "lidarwx/vlp16_packet.hpp"

namespace lidarwx::host {
namespace {

std::uint16_t be16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
}

constexpr std::uint16_t kEtherIpv4 = 0x0800;
constexpr std::uint16_t kEtherIpv6 = 0x86DD;
constexpr std::uint16_t kEtherVlan = 0x8100;
constexpr std::uint16_t kEtherQinQ = 0x88A8;
constexpr std::uint8_t kProtoUdp = 17;

bool parse_ip(const std::uint8_t* p, std::size_t n, UdpView* out) {
  if (n < 1) {
    return false;
  }
  const unsigned version = p[0] >> 4U;
  const std::uint8_t* udp = nullptr;
  std::size_t available = 0;
  if (version == 4) {
    const std::size_t ihl = std::size_t{p[0] & 0x0FU} * 4U;
    if (ihl < 20 || n < ihl || p[9] != kProtoUdp) {
      return false;
    }
    const std::uint16_t flags_fragment = be16(p + 6);
    if ((flags_fragment & 0x3FFFU) != 0U) {
      return false;  // a fragment: the lidar never fragments, so this is not our traffic
    }
    std::size_t total = be16(p + 2);
    if (total < ihl) {
      return false;
    }
    // Some capture tools write a wrong IP total length; the UDP length is checked below.
    total = total > n ? n : total;
    udp = p + ihl;
    available = total - ihl;
  } else if (version == 6) {
    if (n < 40 || p[6] != kProtoUdp) {
      return false;  // extension headers are not expected from a lidar
    }
    const std::size_t payload = be16(p + 4);
    if (40 + payload > n) {
      return false;
    }
    udp = p + 40;
    available = payload;
  } else {
    return false;
  }
  if (available < 8) {
    return false;
  }
  const std::size_t udp_length = be16(udp + 4);
  if (udp_length < 8 || udp_length > available) {
    return false;
  }
  out->payload = udp + 8;
  out->size = udp_length - 8;
  out->dst_port = be16(udp + 2);
  return true;
}

bool parse_ethertype(std::uint16_t type, const std::uint8_t* p, std::size_t n, UdpView* out) {
  for (int tags = 0; (type == kEtherVlan || type == kEtherQinQ) && tags < 2; ++tags) {
    if (n < 4) {
      return false;
    }
    type = be16(p + 2);
    p += 4;
    n -= 4;
  }
  if (type != kEtherIpv4 && type != kEtherIpv6) {
    return false;
  }
  return parse_ip(p, n, out);
}

class PcapReader final : public CaptureReader {
 public:
  PcapReader(pcap_t* handle, const CaptureOptions& options)
      : CaptureReader(Format::pcap), handle_(handle), options_(options),
        linktype_(pcap_datalink(handle)) {}
  ~PcapReader() override { pcap_close(handle_); }

  bool next(Datagram* out) override {
    for (;;) {
      pcap_pkthdr* header = nullptr;
      const u_char* frame = nullptr;
      const int rc = pcap_next_ex(handle_, &header, &frame);
      if (rc == PCAP_ERROR_BREAK) {
        return false;
      }
      if (rc < 0) {
        error_ = pcap_geterr(handle_);
        return false;
      }
      ++stats_.records;
      UdpView udp;
      // A capture cut short (caplen < len) is fine while the whole UDP datagram is in it:
      // extract_udp checks the IP and UDP lengths against what was captured.
      if (!extract_udp(frame, header->caplen, linktype_, &udp)) {
        ++stats_.ignored;
        continue;
      }
      if (!options_.all_udp && udp.dst_port != options_.data_port &&
          udp.dst_port != options_.position_port) {
        if (udp.size == vlp16::kDataPacketSize) {
          ++stats_.data_sized_on_other_ports[udp.dst_port];
        }
        ++stats_.ignored;
        continue;
      }
      ++stats_.delivered;
      out->data = udp.payload;
      out->size = udp.size;
      out->dst_port = udp.dst_port;
      out->host_time_us = static_cast<std::int64_t>(header->ts.tv_sec) * 1000000 +
                          static_cast<std::int64_t>(header->ts.tv_usec);
      return true;
    }
  }

 private:
  pcap_t* handle_;
  CaptureOptions options_;
  int linktype_;
};

class RawReader final : public CaptureReader {
 public:
  RawReader(std::ifstream&& in, std::uint16_t port)
      : CaptureReader(Format::raw), in_(std::move(in)), port_(port) {}

  bool next(Datagram* out) override {
    if (!in_.read(reinterpret_cast<char*>(buffer_), vlp16::kDataPacketSize)) {
      if (!in_.eof()) {
        error_ = "read error";
      }
      return false;
    }
    ++stats_.records;
    ++stats_.delivered;
    out->data = buffer_;
    out->size = vlp16::kDataPacketSize;
    out->host_time_us = kNoHostTime;
    out->dst_port = port_;
    return true;
  }

 private:
  std::ifstream in_;
  std::uint16_t port_;
  std::uint8_t buffer_[vlp16::kDataPacketSize] = {};
};

}  // namespace

bool linktype_supported(int linktype) {
  switch (linktype) {
    case DLT_EN10MB:
    case DLT_LINUX_SLL:
    case DLT_LINUX_SLL2:
    case DLT_RAW:
    case DLT_IPV4:
    case DLT_IPV6:
    case DLT_NULL:
      return true;
    default:
      return false;
  }
}

bool extract_udp(const std::uint8_t* frame, std::size_t captured, int linktype, UdpView* out) {
  switch (linktype) {
    case DLT_EN10MB:
      return captured >= 14 && parse_ethertype(be16(frame + 12), frame + 14, captured - 14, out);
    case DLT_LINUX_SLL:
      return captured >= 16 && parse_ethertype(be16(frame + 14), frame + 16, captured - 16, out);
    case DLT_LINUX_SLL2:
      return captured >= 20 && parse_ethertype(be16(frame), frame + 20, captured - 20, out);
    case DLT_RAW:
    case DLT_IPV4:
    case DLT_IPV6:
      return parse_ip(frame, captured, out);
    case DLT_NULL:
      return captured >= 4 && parse_ip(frame + 4, captured - 4, out);
    default:
      return false;
  }
}

std::unique_ptr<CaptureReader> CaptureReader::open(const std::string& path,
                                                   const CaptureOptions& options,
                                                   std::string* error) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    *error = path + ": " + std::strerror(errno);
    return nullptr;
  }
  if (S_ISDIR(st.st_mode)) {
    *error = path + ": is a directory";
    return nullptr;
  }
  std::FILE* probe = std::fopen(path.c_str(), "rb");
  if (probe == nullptr) {
    *error = path + ": " + std::strerror(errno);
    return nullptr;
  }
  std::uint8_t head[2] = {0, 0};
  const std::size_t got = std::fread(head, 1, 2, probe);
  std::fclose(probe);
  if (st.st_size == 0) {
    *error = path + ": empty file";
    return nullptr;
  }

  char errbuf[PCAP_ERRBUF_SIZE] = {};
  pcap_t* handle =
      pcap_open_offline_with_tstamp_precision(path.c_str(), PCAP_TSTAMP_PRECISION_MICRO, errbuf);
  if (handle != nullptr) {
    const int linktype = pcap_datalink(handle);
    if (!linktype_supported(linktype)) {
      const char* name = pcap_datalink_val_to_name(linktype);
      *error = path + ": link type " + std::to_string(linktype) + " (" +
               (name != nullptr ? name : "unknown") +
               ") is not read; supported: EN10MB (Ethernet), LINUX_SLL, LINUX_SLL2, RAW, "
               "IPV4, IPV6, NULL";
      pcap_close(handle);
      return nullptr;
    }
    return std::make_unique<PcapReader>(handle, options);
  }
  const bool raw_start = got == 2 && head[0] == 0xFF && head[1] == 0xEE;
  const std::size_t size = static_cast<std::size_t>(st.st_size);
  if (raw_start && size % vlp16::kDataPacketSize != 0) {
    *error = path + ": starts like raw VLP-16 payloads, but its size (" + std::to_string(size) +
             " bytes) is not a multiple of " + std::to_string(vlp16::kDataPacketSize);
    return nullptr;
  }
  if (raw_start) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      *error = path + ": " + std::strerror(errno);
      return nullptr;
    }
    return std::make_unique<RawReader>(std::move(in), options.data_port);
  }
  *error = path + ": not a pcap, pcapng or raw VLP-16 payload file (libpcap: " + errbuf + ")";
  return nullptr;
}

bool read_recording(const std::string& path, const CaptureOptions& options,
                    std::vector<RecordedDatagram>* out, std::string* error) {
  auto reader = CaptureReader::open(path, options, error);
  if (!reader) {
    return false;
  }
  Datagram d;
  while (reader->next(&d)) {
    out->push_back({std::vector<std::uint8_t>(d.data, d.data + d.size), d.host_time_us, d.dst_port});
  }
  if (!reader->error().empty()) {
    *error = path + ": " + reader->error();
    return false;
  }
  return true;
}

}  // namespace lidarwx::host
