// Host-side capture reading: extract_udp() on hand-built link-layer frames, and
// CaptureReader on the recordings in tests/data and on broken or unusual files written
// to a private temporary folder.
#include <gtest/gtest.h>
#include <pcap/dlt.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "lidarwx/linux/capture_reader.hpp"
#include "lidarwx/time_resolution.hpp"
#include "lidarwx/vlp16_packet.hpp"

namespace lidarwx::host {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

std::string data_path(const std::string& name) {
  return std::string(LIDARWX_TEST_DATA_DIR) + "/" + name;
}

void put_be16(Bytes& b, std::size_t at, unsigned value) {
  b[at] = static_cast<std::uint8_t>(value >> 8U);
  b[at + 1] = static_cast<std::uint8_t>(value & 0xFFU);
}

// Appends by resize and copy: GCC 12 at -O3 (aarch64) misreports vector::insert of a
// whole vector as an out-of-bounds memcpy (-Warray-bounds).
void append(Bytes& b, const Bytes& tail) {
  const std::size_t n = b.size();
  b.resize(n + tail.size());
  std::copy(tail.begin(), tail.end(), b.begin() + static_cast<std::ptrdiff_t>(n));
}

Bytes payload_of(std::size_t n) {
  Bytes p(n);
  for (std::size_t i = 0; i < n; ++i) {
    p[i] = static_cast<std::uint8_t>(i * 7U + 3U);
  }
  return p;
}

Bytes udp(const Bytes& payload, unsigned dst_port) {
  Bytes b(8);
  put_be16(b, 0, 2368);  // source port
  put_be16(b, 2, dst_port);
  put_be16(b, 4, static_cast<unsigned>(8 + payload.size()));
  append(b, payload);
  return b;
}

// IPv4 header (+ options when ihl_words > 5) around a UDP datagram.
Bytes ipv4(const Bytes& udp_datagram, unsigned flags_fragment = 0x4000, unsigned ihl_words = 5,
           unsigned protocol = 17) {
  const std::size_t header = 4U * ihl_words;
  Bytes b(header, 0);
  b[0] = static_cast<std::uint8_t>(0x40U | ihl_words);
  put_be16(b, 2, static_cast<unsigned>(header + udp_datagram.size()));
  put_be16(b, 6, flags_fragment);
  b[8] = 64;
  b[9] = static_cast<std::uint8_t>(protocol);
  b[12] = 192;
  b[13] = 168;
  b[14] = 1;
  b[15] = 201;
  b[16] = 255;
  b[17] = 255;
  b[18] = 255;
  b[19] = 255;
  append(b, udp_datagram);
  return b;
}

Bytes ipv6(const Bytes& udp_datagram, unsigned next_header = 17) {
  Bytes b(40, 0);
  b[0] = 0x60;
  put_be16(b, 4, static_cast<unsigned>(udp_datagram.size()));
  b[6] = static_cast<std::uint8_t>(next_header);
  b[7] = 64;
  append(b, udp_datagram);
  return b;
}

Bytes ethernet(unsigned ethertype, const Bytes& inner) {
  Bytes b(14, 0);
  for (std::size_t i = 0; i < 6; ++i) {
    b[i] = 0xFF;                                     // broadcast destination
    b[6 + i] = static_cast<std::uint8_t>(0x60 + i);  // source
  }
  put_be16(b, 12, ethertype);
  append(b, inner);
  return b;
}

// One 802.1Q / 802.1ad tag (VLAN id 5) followed by the ethertype of what it carries.
Bytes tag(unsigned inner_type, const Bytes& inner) {
  Bytes b(4, 0);
  put_be16(b, 0, 5);
  put_be16(b, 2, inner_type);
  append(b, inner);
  return b;
}

Bytes linux_sll(unsigned protocol, const Bytes& inner) {
  Bytes b(16, 0);
  put_be16(b, 0, 0);  // to us
  put_be16(b, 2, 1);  // ARPHRD_ETHER
  put_be16(b, 4, 6);  // address length
  put_be16(b, 14, protocol);
  append(b, inner);
  return b;
}

Bytes linux_sll2(unsigned protocol, const Bytes& inner) {
  Bytes b(20, 0);
  put_be16(b, 0, protocol);
  put_be16(b, 8, 1);  // ARPHRD_ETHER
  b[11] = 6;
  append(b, inner);
  return b;
}

struct Extracted {
  bool ok = false;
  Bytes payload;
  std::uint16_t port = 0;
};

Extracted extract(const Bytes& frame, int linktype, std::size_t captured) {
  UdpView view;
  Extracted e;
  e.ok = extract_udp(frame.data(), captured, linktype, &view);
  if (e.ok) {
    e.payload.assign(view.payload, view.payload + view.size);
    e.port = view.dst_port;
  }
  return e;
}

Extracted extract(const Bytes& frame, int linktype) {
  return extract(frame, linktype, frame.size());
}

// ---- extract_udp --------------------------------------------------------------------------

TEST(ExtractUdp, EthernetIpv4GivesThePayloadAndDestinationPort) {
  const Bytes payload = payload_of(1206);
  const Bytes frame = ethernet(0x0800, ipv4(udp(payload, 2368)));
  ASSERT_EQ(frame.size(), 1248U);  // the manual's frame size
  const Extracted e = extract(frame, DLT_EN10MB);
  ASSERT_TRUE(e.ok);
  EXPECT_EQ(e.payload, payload);
  EXPECT_EQ(e.port, 2368);
  // The payload view points into the frame: 42 bytes of headers.
  UdpView view;
  ASSERT_TRUE(extract_udp(frame.data(), frame.size(), DLT_EN10MB, &view));
  EXPECT_EQ(view.payload, frame.data() + 42);
}

TEST(ExtractUdp, DontFragmentFlagAndIpOptionsAreAccepted) {
  const Bytes payload = payload_of(512);
  EXPECT_TRUE(extract(ethernet(0x0800, ipv4(udp(payload, 8308), 0x0000)), DLT_EN10MB).ok);
  const Extracted with_options =
      extract(ethernet(0x0800, ipv4(udp(payload, 8308), 0x4000, 7)), DLT_EN10MB);
  ASSERT_TRUE(with_options.ok);
  EXPECT_EQ(with_options.payload, payload);
  EXPECT_EQ(with_options.port, 8308);
}

TEST(ExtractUdp, FragmentsAreRejected) {
  const Bytes d = udp(payload_of(100), 2368);
  EXPECT_FALSE(extract(ethernet(0x0800, ipv4(d, 0x2000)), DLT_EN10MB).ok);  // first fragment (MF)
  EXPECT_FALSE(extract(ethernet(0x0800, ipv4(d, 0x0010)), DLT_EN10MB).ok);  // offset 16 * 8
  EXPECT_FALSE(extract(ethernet(0x0800, ipv4(d, 0x0001)), DLT_EN10MB).ok);  // last fragment
}

TEST(ExtractUdp, VlanAndQinQTagsAreSkipped) {
  const Bytes payload = payload_of(1206);
  const Bytes ip = ipv4(udp(payload, 2368));
  const Extracted single = extract(ethernet(0x8100, tag(0x0800, ip)), DLT_EN10MB);
  ASSERT_TRUE(single.ok);
  EXPECT_EQ(single.payload, payload);
  const Extracted qinq = extract(ethernet(0x88A8, tag(0x8100, tag(0x0800, ip))), DLT_EN10MB);
  ASSERT_TRUE(qinq.ok);
  EXPECT_EQ(qinq.payload, payload);
  // A truncated tag.
  const Bytes stub = ethernet(0x8100, Bytes{0x00, 0x05});
  EXPECT_FALSE(extract(stub, DLT_EN10MB).ok);
}

TEST(ExtractUdp, Ipv6IsAccepted) {
  const Bytes payload = payload_of(1206);
  const Extracted e = extract(ethernet(0x86DD, ipv6(udp(payload, 2368))), DLT_EN10MB);
  ASSERT_TRUE(e.ok);
  EXPECT_EQ(e.payload, payload);
  EXPECT_EQ(e.port, 2368);
  // Over VLAN as well.
  EXPECT_TRUE(extract(ethernet(0x8100, tag(0x86DD, ipv6(udp(payload, 2368)))), DLT_EN10MB).ok);
  // Extension headers (here: hop-by-hop, next header 0) are not followed.
  EXPECT_FALSE(extract(ethernet(0x86DD, ipv6(udp(payload, 2368), 0)), DLT_EN10MB).ok);
}

TEST(ExtractUdp, LinuxCookedCapturesV1AndV2) {
  const Bytes payload = payload_of(1206);
  const Extracted v1 = extract(linux_sll(0x0800, ipv4(udp(payload, 2368))), DLT_LINUX_SLL);
  ASSERT_TRUE(v1.ok);
  EXPECT_EQ(v1.payload, payload);
  const Extracted v2 = extract(linux_sll2(0x86DD, ipv6(udp(payload, 8308))), DLT_LINUX_SLL2);
  ASSERT_TRUE(v2.ok);
  EXPECT_EQ(v2.payload, payload);
  EXPECT_EQ(v2.port, 8308);
  // The same bytes read as Ethernet do not parse (SLL's protocol is not at offset 12).
  EXPECT_FALSE(extract(linux_sll(0x0800, ipv4(udp(payload, 2368))), DLT_EN10MB).ok);
}

TEST(ExtractUdp, RawIpAndBsdLoopback) {
  const Bytes payload = payload_of(64);
  const Bytes ip = ipv4(udp(payload, 2368));
  const Extracted raw = extract(ip, DLT_RAW);
  ASSERT_TRUE(raw.ok);
  EXPECT_EQ(raw.payload, payload);
  Bytes null_frame = {2, 0, 0, 0};  // AF_INET, host byte order
  append(null_frame, ip);
  EXPECT_TRUE(extract(null_frame, DLT_NULL).ok);
  EXPECT_TRUE(extract(ipv6(udp(payload, 2368)), DLT_RAW).ok);
}

TEST(ExtractUdp, OtherProtocolsAndLinkTypesAreRejected) {
  const Bytes d = udp(payload_of(100), 2368);
  EXPECT_FALSE(extract(ethernet(0x0800, ipv4(d, 0x4000, 5, 6)), DLT_EN10MB).ok);  // TCP
  EXPECT_FALSE(extract(ethernet(0x0806, ipv4(d)), DLT_EN10MB).ok);                // ARP
  EXPECT_FALSE(extract(ethernet(0x0800, ipv4(d)), DLT_IEEE802_11).ok);
  Bytes bad_version = ethernet(0x0800, ipv4(d));
  bad_version[14] = 0x55;  // version 5
  EXPECT_FALSE(extract(bad_version, DLT_EN10MB).ok);
  Bytes short_ihl = ethernet(0x0800, ipv4(d));
  short_ihl[14] = 0x44;  // IHL 16 bytes < 20
  EXPECT_FALSE(extract(short_ihl, DLT_EN10MB).ok);
}

TEST(ExtractUdp, TruncatedFramesAreRejected) {
  const Bytes frame = ethernet(0x0800, ipv4(udp(payload_of(1206), 2368)));
  EXPECT_TRUE(extract(frame, DLT_EN10MB, frame.size()).ok);
  // One byte short of the UDP length, and every header boundary.
  for (const std::size_t captured :
       {frame.size() - 1, std::size_t{42}, std::size_t{41}, std::size_t{34}, std::size_t{33},
        std::size_t{14}, std::size_t{13}, std::size_t{0}}) {
    EXPECT_FALSE(extract(frame, DLT_EN10MB, captured).ok) << captured;
  }
  const Bytes v6 = ethernet(0x86DD, ipv6(udp(payload_of(100), 2368)));
  EXPECT_FALSE(extract(v6, DLT_EN10MB, v6.size() - 1).ok);
  EXPECT_FALSE(extract(v6, DLT_EN10MB, 14 + 39).ok);
  const Bytes sll = linux_sll(0x0800, ipv4(udp(payload_of(10), 2368)));
  EXPECT_FALSE(extract(sll, DLT_LINUX_SLL, 15).ok);
}

TEST(ExtractUdp, InconsistentLengthsAreRejected) {
  Bytes udp_too_long = ethernet(0x0800, ipv4(udp(payload_of(100), 2368)));
  put_be16(udp_too_long, 14 + 20 + 4, 8 + 101);  // UDP claims one byte more than there is
  EXPECT_FALSE(extract(udp_too_long, DLT_EN10MB).ok);
  Bytes udp_too_short = ethernet(0x0800, ipv4(udp(payload_of(100), 2368)));
  put_be16(udp_too_short, 14 + 20 + 4, 7);  // less than its own header
  EXPECT_FALSE(extract(udp_too_short, DLT_EN10MB).ok);
  Bytes ip_total_too_small = ethernet(0x0800, ipv4(udp(payload_of(100), 2368)));
  put_be16(ip_total_too_small, 14 + 2, 19);  // smaller than the IP header
  EXPECT_FALSE(extract(ip_total_too_small, DLT_EN10MB).ok);
}

TEST(ExtractUdp, EthernetPaddingIsNotPartOfThePayload) {
  Bytes frame = ethernet(0x0800, ipv4(udp(payload_of(4), 2368)));
  frame.resize(60, 0);  // minimum Ethernet frame, zero padded
  const Extracted e = extract(frame, DLT_EN10MB);
  ASSERT_TRUE(e.ok);
  EXPECT_EQ(e.payload, payload_of(4));
}

TEST(ExtractUdp, IpTotalLengthBeyondTheCaptureIsToleratedWhenUdpIsComplete) {
  Bytes frame = ethernet(0x0800, ipv4(udp(payload_of(200), 2368)));
  put_be16(frame, 14 + 2, 4000);  // some capture tools write a wrong total length
  const Extracted e = extract(frame, DLT_EN10MB);
  ASSERT_TRUE(e.ok);
  EXPECT_EQ(e.payload.size(), 200U);
}

// ---- CaptureReader on the recordings ------------------------------------------------------

struct RecordingCounts {
  const char* name;
  std::size_t data;
  std::size_t position;
  std::int64_t first_host_time_s;  // from the pcap record header
};

class RecordingReading : public testing::TestWithParam<RecordingCounts> {};

TEST_P(RecordingReading, DeliversEveryDataAndPositionDatagram) {
  const RecordingCounts c = GetParam();
  std::string error;
  auto reader = CaptureReader::open(data_path(c.name), CaptureOptions{}, &error);
  ASSERT_NE(reader, nullptr) << error;
  EXPECT_EQ(reader->format(), CaptureReader::Format::pcap);
  std::size_t data = 0;
  std::size_t position = 0;
  std::int64_t previous = INT64_MIN;
  Datagram d;
  while (reader->next(&d)) {
    if (data + position == 0) {
      EXPECT_EQ(d.host_time_us / 1000000, c.first_host_time_s);
    }
    EXPECT_GE(d.host_time_us, previous);
    previous = d.host_time_us;
    if (d.dst_port == 2368) {
      ASSERT_EQ(d.size, vlp16::kDataPacketSize);
      EXPECT_EQ(d.data[0], 0xFF);
      EXPECT_EQ(d.data[1], 0xEE);
      ++data;
    } else {
      EXPECT_EQ(d.dst_port, 8308);
      EXPECT_EQ(d.size, vlp16::kPositionPacketSize);
      ++position;
    }
  }
  EXPECT_TRUE(reader->error().empty()) << reader->error();
  EXPECT_EQ(data, c.data);
  EXPECT_EQ(position, c.position);
  EXPECT_EQ(reader->stats().records, c.data + c.position);
  EXPECT_EQ(reader->stats().delivered, c.data + c.position);
  EXPECT_EQ(reader->stats().ignored, 0U);
  EXPECT_FALSE(reader->next(&d));  // stays at the end
}

INSTANTIATE_TEST_SUITE_P(
    TestData, RecordingReading,
    testing::Values(RecordingCounts{"rustlidar_strongest_2018.pcap", 84, 0, 1525347606},
                    RecordingCounts{"rustlidar_strongest_2014_factory0x21.pcap", 84, 16,
                                    1415644617},
                    RecordingCounts{"veloview_strongest_20hz_first400.pcap", 337, 63, 1415069209},
                    RecordingCounts{"rustlidar_hdl32e_first120.pcap", 108, 12, 1355263365}),
    [](const testing::TestParamInfo<RecordingCounts>& param_info) {
      std::string name = param_info.param.name;
      for (char& ch : name) {
        if (!std::isalnum(static_cast<unsigned char>(ch))) {
          ch = '_';
        }
      }
      return name;
    });

TEST(CaptureReader, RawPayloadFileIsReadAsBackToBackDataPackets) {
  const std::string path = data_path("einride_strongest_400pkts.bin");
  std::ifstream in(path, std::ios::binary);
  const Bytes file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(file.size(), 400U * 1206U);
  std::string error;
  auto reader = CaptureReader::open(path, CaptureOptions{}, &error);
  ASSERT_NE(reader, nullptr) << error;
  EXPECT_EQ(reader->format(), CaptureReader::Format::raw);
  std::size_t n = 0;
  Datagram d;
  while (reader->next(&d)) {
    ASSERT_EQ(d.size, 1206U);
    EXPECT_EQ(d.host_time_us, kNoHostTime);
    EXPECT_EQ(d.dst_port, 2368);
    EXPECT_TRUE(
        std::equal(d.data, d.data + d.size, file.begin() + static_cast<std::ptrdiff_t>(n * 1206)))
        << "payload " << n;
    ++n;
  }
  EXPECT_EQ(n, 400U);
  EXPECT_TRUE(reader->error().empty());
  EXPECT_EQ(reader->stats().delivered, 400U);
}

TEST(CaptureReader, OtherDataPortIgnoresTheDataPackets) {
  CaptureOptions options;
  options.data_port = 9999;
  std::string error;
  auto reader =
      CaptureReader::open(data_path("rustlidar_strongest_2014_factory0x21.pcap"), options, &error);
  ASSERT_NE(reader, nullptr) << error;
  Datagram d;
  std::size_t n = 0;
  while (reader->next(&d)) {
    EXPECT_EQ(d.dst_port, 8308);
    ++n;
  }
  EXPECT_EQ(n, 16U);
  EXPECT_EQ(reader->stats().ignored, 84U);
  EXPECT_EQ(reader->stats().records, 100U);
}

TEST(CaptureReader, ReadRecordingKeepsEveryDatagramInOrder) {
  std::vector<RecordedDatagram> all;
  std::string error;
  ASSERT_TRUE(read_recording(data_path("rustlidar_strongest_2014_factory0x21.pcap"),
                             CaptureOptions{}, &all, &error))
      << error;
  ASSERT_EQ(all.size(), 100U);
  std::size_t position = 0;
  for (const RecordedDatagram& r : all) {
    position += r.dst_port == 8308 ? 1U : 0U;
    EXPECT_EQ(r.bytes.size(), r.dst_port == 8308 ? 512U : 1206U);
  }
  EXPECT_EQ(position, 16U);
  for (std::size_t i = 1; i < all.size(); ++i) {
    EXPECT_GE(all[i].host_time_us, all[i - 1].host_time_us);
  }
}

// ---- broken and synthetic files -----------------------------------------------------------

class CaptureFiles : public testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() /
           ("lidarwx_capture_test_" + std::to_string(::getpid()) + "_" + std::to_string(rd()));
    ASSERT_TRUE(fs::create_directory(dir_)) << dir_;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  std::string write(const std::string& name, const Bytes& bytes) {
    const fs::path path = dir_ / name;
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    return path.string();
  }

  std::string open_error(const std::string& path) {
    std::string error;
    auto reader = CaptureReader::open(path, CaptureOptions{}, &error);
    EXPECT_EQ(reader, nullptr);
    return error;
  }

  fs::path dir_;
};

void put_le32(Bytes& b, std::uint32_t v) {
  for (unsigned i = 0; i < 4; ++i) {
    b.push_back(static_cast<std::uint8_t>((v >> (8U * i)) & 0xFFU));
  }
}

void put_le16(Bytes& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v & 0xFFU));
  b.push_back(static_cast<std::uint8_t>(v >> 8U));
}

// A classic microsecond pcap file.
struct PcapFile {
  explicit PcapFile(std::uint32_t linktype) {
    put_le32(bytes, 0xA1B2C3D4U);
    put_le16(bytes, 2);
    put_le16(bytes, 4);
    put_le32(bytes, 0);
    put_le32(bytes, 0);
    put_le32(bytes, 65535);
    put_le32(bytes, linktype);
  }
  void add(const Bytes& frame, std::uint32_t sec, std::uint32_t usec, std::size_t caplen,
           std::size_t len) {
    put_le32(bytes, sec);
    put_le32(bytes, usec);
    put_le32(bytes, static_cast<std::uint32_t>(caplen));
    put_le32(bytes, static_cast<std::uint32_t>(len));
    bytes.insert(bytes.end(), frame.begin(), frame.begin() + static_cast<std::ptrdiff_t>(caplen));
  }
  void add(const Bytes& frame, std::uint32_t sec, std::uint32_t usec) {
    add(frame, sec, usec, frame.size(), frame.size());
  }
  Bytes bytes;
};

TEST_F(CaptureFiles, MissingFileNamesTheFileAndTheSystemReason) {
  const std::string path = (dir_ / "no_such_recording.pcap").string();
  const std::string error = open_error(path);
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("No such file or directory"), std::string::npos) << error;
}

TEST_F(CaptureFiles, DirectoryIsRejected) {
  const std::string error = open_error(dir_.string());
  EXPECT_NE(error.find(dir_.string()), std::string::npos) << error;
  EXPECT_NE(error.find("directory"), std::string::npos) << error;
}

TEST_F(CaptureFiles, EmptyFileIsRejected) {
  const std::string path = write("empty.pcap", {});
  const std::string error = open_error(path);
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("empty"), std::string::npos) << error;
}

TEST_F(CaptureFiles, TextFileIsRejectedWithItsName) {
  const std::string text = "timestamp,x,y,z\n0,1,2,3\nthis is not a lidar recording\n";
  const std::string path = write("points.csv", Bytes(text.begin(), text.end()));
  const std::string error = open_error(path);
  EXPECT_EQ(error.rfind(path + ": ", 0), 0U) << error;
  EXPECT_NE(error.find("not a pcap"), std::string::npos) << error;
}

TEST_F(CaptureFiles, RawFileMustStartWithABlockFlagAndHoldWholePayloads) {
  Bytes packet(1206, 0);
  packet[0] = 0xFF;
  packet[1] = 0xEE;
  Bytes odd = packet;
  append(odd, packet);
  odd.push_back(0);  // 2413 bytes
  EXPECT_NE(open_error(write("odd.bin", odd)).find("odd.bin"), std::string::npos);
  Bytes no_flag(1206, 0);
  EXPECT_NE(open_error(write("noflag.bin", no_flag)).find("noflag.bin"), std::string::npos);
  // Two whole payloads do open.
  Bytes two = packet;
  append(two, packet);
  two[1206 + 5] = 42;
  std::string error;
  auto reader = CaptureReader::open(write("two.bin", two), CaptureOptions{}, &error);
  ASSERT_NE(reader, nullptr) << error;
  Datagram d;
  ASSERT_TRUE(reader->next(&d));
  EXPECT_EQ(d.data[5], 0);
  ASSERT_TRUE(reader->next(&d));
  EXPECT_EQ(d.data[5], 42);
  EXPECT_FALSE(reader->next(&d));
  EXPECT_TRUE(reader->error().empty());
}

TEST_F(CaptureFiles, PcapSkipsFragmentsTruncatedRecordsAndOtherPorts) {
  const Bytes data = payload_of(1206);
  const Bytes position = payload_of(512);
  PcapFile pcap(DLT_EN10MB);
  pcap.add(ethernet(0x0800, ipv4(udp(data, 2368))), 100, 1);
  pcap.add(ethernet(0x0800, ipv4(udp(data, 2368), 0x2000)), 100, 2);  // fragment
  const Bytes whole = ethernet(0x0800, ipv4(udp(data, 2368)));
  pcap.add(whole, 100, 3, 200, whole.size());                                  // snapped record
  pcap.add(ethernet(0x0800, ipv4(udp(data, 53))), 100, 4);                     // another port
  pcap.add(ethernet(0x8100, tag(0x0800, ipv4(udp(position, 8308)))), 100, 5);  // position, VLAN
  pcap.add(ethernet(0x86DD, ipv6(udp(data, 2368))), 101, 999999);
  std::string error;
  auto reader = CaptureReader::open(write("mixed.pcap", pcap.bytes), CaptureOptions{}, &error);
  ASSERT_NE(reader, nullptr) << error;
  Datagram d;
  ASSERT_TRUE(reader->next(&d));
  EXPECT_EQ(d.size, 1206U);
  EXPECT_EQ(d.host_time_us, 100000001);
  EXPECT_TRUE(std::equal(d.data, d.data + d.size, data.begin()));
  ASSERT_TRUE(reader->next(&d));
  EXPECT_EQ(d.size, 512U);
  EXPECT_EQ(d.dst_port, 8308);
  EXPECT_EQ(d.host_time_us, 100000005);
  ASSERT_TRUE(reader->next(&d));
  EXPECT_EQ(d.size, 1206U);
  EXPECT_EQ(d.host_time_us, 101999999);
  EXPECT_FALSE(reader->next(&d));
  EXPECT_TRUE(reader->error().empty()) << reader->error();
  EXPECT_EQ(reader->stats().records, 6U);
  EXPECT_EQ(reader->stats().delivered, 3U);
  EXPECT_EQ(reader->stats().ignored, 3U);
}

TEST_F(CaptureFiles, LinuxCookedPcapIsRead) {
  PcapFile pcap(DLT_LINUX_SLL);
  pcap.add(linux_sll(0x0800, ipv4(udp(payload_of(1206), 2368))), 7, 0);
  std::string error;
  auto reader = CaptureReader::open(write("sll.pcap", pcap.bytes), CaptureOptions{}, &error);
  ASSERT_NE(reader, nullptr) << error;
  Datagram d;
  ASSERT_TRUE(reader->next(&d));
  EXPECT_EQ(d.size, 1206U);
  EXPECT_EQ(d.host_time_us, 7000000);
  EXPECT_FALSE(reader->next(&d));
}

TEST_F(CaptureFiles, RawIpPcapIsRead) {
  // Files store LINKTYPE_RAW = 101; libpcap maps it to its DLT_RAW value.
  PcapFile pcap(101);
  pcap.add(ipv4(udp(payload_of(1206), 2368)), 9, 5);
  pcap.add(ipv6(udp(payload_of(512), 8308)), 9, 6);
  std::string error;
  auto reader = CaptureReader::open(write("raw_ip.pcap", pcap.bytes), CaptureOptions{}, &error);
  ASSERT_NE(reader, nullptr) << error;
  Datagram d;
  ASSERT_TRUE(reader->next(&d));
  EXPECT_EQ(d.size, 1206U);
  ASSERT_TRUE(reader->next(&d));
  EXPECT_EQ(d.size, 512U);
  EXPECT_EQ(d.dst_port, 8308);
  EXPECT_FALSE(reader->next(&d));
}

TEST_F(CaptureFiles, PcapCutInsideARecordEndsWithAnError) {
  PcapFile pcap(DLT_EN10MB);
  pcap.add(ethernet(0x0800, ipv4(udp(payload_of(1206), 2368))), 1, 0);
  pcap.add(ethernet(0x0800, ipv4(udp(payload_of(1206), 2368))), 1, 1);
  pcap.bytes.resize(pcap.bytes.size() - 100);  // the second record's data is cut short
  std::string error;
  auto reader = CaptureReader::open(write("cut.pcap", pcap.bytes), CaptureOptions{}, &error);
  ASSERT_NE(reader, nullptr) << error;
  Datagram d;
  EXPECT_TRUE(reader->next(&d));
  EXPECT_FALSE(reader->next(&d));
  EXPECT_FALSE(reader->error().empty());
  std::vector<RecordedDatagram> all;
  EXPECT_FALSE(read_recording((dir_ / "cut.pcap").string(), CaptureOptions{}, &all, &error));
  EXPECT_NE(error.find("cut.pcap"), std::string::npos) << error;
}

}  // namespace
}  // namespace lidarwx::host
