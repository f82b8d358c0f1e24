#include "support/packet_builder.hpp"

#include <cmath>

namespace lidarwx::test {

PacketStream::PacketStream(const StreamSpec& spec)
    : spec_(spec),
      azimuth_cdeg_(spec.start_azimuth_cdeg),
      timestamp_ns_(static_cast<double>(spec.start_timestamp_us) * 1000.0),
      step_cdeg_(spec.rpm / 60.0 * 36000.0 * static_cast<double>(vlp16::kBlockNs) * 1e-9) {}

std::size_t PacketStream::groups_per_packet() const {
  return spec_.mode == vlp16::ReturnMode::dual ? vlp16::kBlocksPerPacket / 2
                                               : vlp16::kBlocksPerPacket;
}

Packet PacketStream::next(const GroupFiller& fill) {
  Packet p{};
  const auto ts = static_cast<std::uint32_t>(
      std::llround(timestamp_ns_ / 1000.0) % static_cast<long long>(vlp16::kMicrosecondsPerHour));
  vlp16::init_data_packet(p.data(), spec_.mode, spec_.product, ts);
  for (std::size_t g = 0; g < groups_per_packet(); ++g) {
    const double az = std::fmod(azimuth_cdeg_ + step_cdeg_ * static_cast<double>(g), 36000.0);
    const auto a = static_cast<std::uint16_t>(std::lround(az) % 36000);
    vlp16::set_group_azimuth(p.data(), spec_.mode, g, a);
    if (fill) {
      fill(p, g, a);
    }
  }
  skip(1);
  return p;
}

void PacketStream::skip(std::size_t n) {
  const double groups = static_cast<double>(groups_per_packet() * n);
  azimuth_cdeg_ = std::fmod(azimuth_cdeg_ + step_cdeg_ * groups, 36000.0);
  timestamp_ns_ += groups * static_cast<double>(vlp16::kBlockNs);
}

GroupFiller uniform_filler(vlp16::ReturnMode mode, vlp16::Echo strongest, vlp16::Echo last) {
  return [mode, strongest, last](Packet& p, std::size_t group, std::uint16_t) {
    for (std::size_t k = 0; k < vlp16::kRecordsPerBlock; ++k) {
      if (mode == vlp16::ReturnMode::dual) {
        vlp16::set_dual_pair(p.data(), group, k, strongest, last);
      } else {
        vlp16::set_single_return(p.data(), group, k, strongest);
      }
    }
  };
}

std::vector<Packet> make_stream(const StreamSpec& spec, std::size_t packets,
                                const GroupFiller& fill) {
  PacketStream stream(spec);
  std::vector<Packet> out;
  out.reserve(packets);
  for (std::size_t i = 0; i < packets; ++i) {
    out.push_back(stream.next(fill));
  }
  return out;
}

}  // namespace lidarwx::test
