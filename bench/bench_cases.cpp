#include "bench_cases.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include "lidarwx/roi.hpp"
#include "lidarwx/sensor_model.hpp"
#include "lidarwx/vlp16_decoder.hpp"
#include "lidarwx/vlp16_encoder.hpp"

#ifndef LIDARWX_BENCH_DATA_DIR
#define LIDARWX_BENCH_DATA_DIR "tests/data"
#endif

namespace lidarwx::bench {
namespace {

constexpr std::uint16_t kRawPerMetre = 500;  // VLP-16 distance unit: 2 mm

// A 32-bit integer hash (lowbias32): deterministic "noise" for the synthetic scenes.
std::uint32_t mix(std::uint32_t x) {
  x ^= x >> 16U;
  x *= 0x7feb352dU;
  x ^= x >> 15U;
  x *= 0x846ca68bU;
  x ^= x >> 16U;
  return x;
}

// Uniform in [lo, hi) raw units.
std::uint16_t uniform_raw(std::uint32_t key, std::uint32_t lo, std::uint32_t hi) {
  return static_cast<std::uint16_t>(lo + mix(key) % (hi - lo));
}

std::uint32_t timestamp_of(const Packet& p) { return vlp16::packet_timestamp_us(p.data()); }

std::uint32_t replay_shift(const std::vector<Packet>& packets) {
  const std::uint32_t hour = vlp16::kMicrosecondsPerHour;
  const std::uint32_t span = static_cast<std::uint32_t>(
      (std::uint64_t{timestamp_of(packets.back())} + hour - timestamp_of(packets.front())) % hour);
  const std::uint32_t period = static_cast<std::uint32_t>(
      (std::uint64_t{timestamp_of(packets[1])} + hour - timestamp_of(packets[0])) % hour);
  return span + period;
}

std::vector<Packet> load_recording(const std::string& path, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = "cannot open " + path;
    return {};
  }
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
  if (bytes.size() < 2 * vlp16::kDataPacketSize || bytes.size() % vlp16::kDataPacketSize != 0) {
    *error = path + ": not a sequence of 1206-byte VLP-16 payloads";
    return {};
  }
  std::vector<Packet> packets(bytes.size() / vlp16::kDataPacketSize);
  for (std::size_t i = 0; i < packets.size(); ++i) {
    for (std::size_t b = 0; b < vlp16::kDataPacketSize; ++b) {
      packets[i][b] = static_cast<std::uint8_t>(bytes[i * vlp16::kDataPacketSize + b]);
    }
  }
  return packets;
}

// A street scene at 600 rpm: the downward lasers hit the ground (sensor 1.8 m up), the
// others a facade whose distance swings between 8 and 53 m with the azimuth; both clamped
// to 2-57 m, with up to +-0.25 m of noise. The last echo lies 0.3-2.8 m behind the
// strongest (rain, foliage), so no pair is identical and both returns are reported.
std::vector<Packet> make_dense_full() {
  test::StreamSpec spec;
  spec.mode = vlp16::ReturnMode::dual;
  spec.product = static_cast<std::uint8_t>(vlp16::ProductId::vlp16);
  spec.rpm = 600.0;
  spec.start_timestamp_us = 1000;
  spec.start_azimuth_cdeg = 0.0;
  const test::GroupFiller fill = [](Packet& p, std::size_t group, std::uint16_t azimuth) {
    const double az_rad = static_cast<double>(azimuth) * 3.14159265358979323846 / 18000.0;
    const double facade_m = 30.5 + 22.5 * std::sin(3.0 * az_rad + 0.7);
    for (std::size_t k = 0; k < vlp16::kRecordsPerBlock; ++k) {
      const std::size_t laser = k & 15U;
      const double elevation_deg = static_cast<double>(kVlp16Geometry.elevation_cdeg[laser]) / 100.0;
      double range_m = facade_m;
      if (elevation_deg < 0.0) {
        const double ground_m = 1.8 / std::sin(-elevation_deg * 3.14159265358979323846 / 180.0);
        range_m = ground_m < range_m ? ground_m : range_m;
      }
      const std::uint32_t key = (std::uint32_t{azimuth} << 5U) | static_cast<std::uint32_t>(k);
      range_m += (static_cast<double>(mix(key) % 501U) - 250.0) / 1000.0;
      range_m = range_m < 2.0 ? 2.0 : (range_m > 57.0 ? 57.0 : range_m);
      const auto strongest_raw = static_cast<std::uint16_t>(std::lround(range_m * kRawPerMetre));
      const std::uint16_t behind = uniform_raw(key ^ 0x9e3779b9U, 150U, 1400U);  // 0.3-2.8 m
      vlp16::Echo strongest{strongest_raw, static_cast<std::uint8_t>(60U + mix(key + 1U) % 190U)};
      vlp16::Echo last{static_cast<std::uint16_t>(strongest_raw + behind),
                       static_cast<std::uint8_t>(5U + mix(key + 2U) % 50U)};
      vlp16::set_dual_pair(p.data(), group, k, strongest, last);
    }
  };
  return test::make_stream(spec, kSetPackets, fill);
}

// Packets facing the ROI: packet i starts at -2.00 .. -0.40 deg and its six groups advance
// by the 600 rpm step (39.8 cdeg), so every return (group azimuth + up to one step) lies
// within +-2 deg of straight ahead. Strongest 3-17 m, last 0.2-2 m behind it (<= 19 m).
std::vector<Packet> make_dense_roi() {
  constexpr double kStepCdeg = 600.0 / 60.0 * 36000.0 * vlp16::kBlockNs * 1e-9;
  constexpr std::size_t kGroups = vlp16::kBlocksPerPacket / 2;
  std::vector<Packet> packets(kSetPackets);
  for (std::size_t i = 0; i < packets.size(); ++i) {
    Packet& p = packets[i];
    const double t_us = 1000.0 + static_cast<double>(i * kGroups * vlp16::kBlockNs) / 1000.0;
    vlp16::init_data_packet(p.data(), vlp16::ReturnMode::dual,
                            static_cast<std::uint8_t>(vlp16::ProductId::vlp16),
                            static_cast<std::uint32_t>(std::llround(t_us)));
    const std::uint32_t start = 35800U + static_cast<std::uint32_t>((i * 37U) % 161U);
    for (std::size_t g = 0; g < kGroups; ++g) {
      const auto az = static_cast<std::uint16_t>(
          (start + static_cast<std::uint32_t>(std::lround(kStepCdeg * static_cast<double>(g)))) %
          kFullTurnCdeg);
      vlp16::set_group_azimuth(p.data(), vlp16::ReturnMode::dual, g, az);
      for (std::size_t k = 0; k < vlp16::kRecordsPerBlock; ++k) {
        const std::uint32_t key =
            static_cast<std::uint32_t>((i * kGroups + g) * vlp16::kRecordsPerBlock + k);
        const std::uint16_t s = uniform_raw(key, 3U * kRawPerMetre, 17U * kRawPerMetre);
        const std::uint16_t behind = uniform_raw(key ^ 0x9e3779b9U, 100U, 1000U);  // 0.2-2 m
        vlp16::Echo strongest{s, static_cast<std::uint8_t>(60U + mix(key + 1U) % 190U)};
        vlp16::Echo last{static_cast<std::uint16_t>(s + behind),
                         static_cast<std::uint8_t>(5U + mix(key + 2U) % 50U)};
        vlp16::set_dual_pair(p.data(), g, k, strongest, last);
      }
    }
  }
  return packets;
}

struct CountingVisitor {
  const RoiPrefilter& prefilter;
  const RoiBox& roi;
  SetStats& stats;
  std::uint16_t azimuth = 0;
  std::uint16_t step = 0;
  std::uint16_t max_raw = 0;

  void begin_group(std::uint16_t a, std::uint16_t s) {
    azimuth = a;
    step = s;
    max_raw = prefilter.max_distance_raw(a);
  }
  void begin_sequence(std::uint16_t) {}
  void on_return(std::uint32_t record, std::uint16_t distance_raw, std::uint8_t intensity,
                 std::uint8_t echo) {
    stats.returns_per_packet += 1.0;
    if (distance_raw > max_raw) {
      return;
    }
    stats.prefilter_pass_per_packet += 1.0;
    const Point p = vlp16::make_point(kVlp16Geometry, record & 15U, distance_raw, intensity,
                                      vlp16::interpolate_azimuth(azimuth, step, record), echo);
    if (roi.contains(p)) {
      stats.roi_returns_per_packet += 1.0;
    }
  }
};

}  // namespace

const char* case_name(Case c) {
  switch (c) {
    case Case::real: return "real";
    case Case::dense_full: return "dense_full";
    case Case::dense_roi: return "dense_roi";
  }
  return "?";
}

bool parse_case(const std::string& name, Case* out) {
  for (const Case c : kAllCases) {
    if (name == case_name(c)) {
      *out = c;
      return true;
    }
  }
  return false;
}

std::string default_recording_path() {
  const char* env = std::getenv("LIDARWX_RECORDING");
  if (env != nullptr && *env != '\0') {
    return env;
  }
  return std::string(LIDARWX_BENCH_DATA_DIR) + "/einride_strongest_400pkts.bin";
}

PacketSet make_set(Case c, const std::string& recording_path, std::string* error) {
  PacketSet set;
  switch (c) {
    case Case::real: set.packets = load_recording(recording_path, error); break;
    case Case::dense_full: set.packets = make_dense_full(); break;
    case Case::dense_roi: set.packets = make_dense_roi(); break;
  }
  if (set.packets.size() >= 2) {
    set.replay_shift_us = replay_shift(set.packets);
  }
  return set;
}

void restamp(std::vector<Packet>& packets, std::uint32_t shift_us) {
  for (Packet& p : packets) {
    const auto t = static_cast<std::uint32_t>(
        (std::uint64_t{timestamp_of(p)} + shift_us) % vlp16::kMicrosecondsPerHour);
    vlp16::write_u32(p.data() + vlp16::kTimestampOffset, t);
  }
}

std::vector<Packet> make_sequence(const PacketSet& set, std::size_t count) {
  std::vector<Packet> out;
  out.reserve(count);
  std::vector<Packet> copy = set.packets;
  while (out.size() < count && !copy.empty()) {
    for (std::size_t i = 0; i < copy.size() && out.size() < count; ++i) {
      out.push_back(copy[i]);
    }
    restamp(copy, set.replay_shift_us);
  }
  return out;
}

PipelineConfig bench_config() { return PipelineConfig{}; }

std::uint32_t read_every_byte(const std::uint8_t* data, std::size_t size) {
  std::uint32_t sum = 0;
  for (std::size_t i = 0; i < size; ++i) {
    sum += data[i];
  }
  return sum;
}

SetStats describe(const PacketSet& set) {
  SetStats stats;
  const PipelineConfig config = bench_config();
  RoiPrefilter prefilter;
  prefilter.configure(config.roi, kVlp16Geometry);
  std::size_t decoded = 0;
  for (const Packet& p : set.packets) {
    vlp16::PacketLayout layout{};
    if (vlp16::check_data_packet(p.data(), p.size(), config.return_mode, config.max_step_cdeg,
                                 layout) != vlp16::PacketCheck::ok) {
      stats.rejected_packets += 1;
      continue;
    }
    CountingVisitor visitor{prefilter, config.roi, stats};
    vlp16::walk_returns(p.data(), layout, visitor);
    decoded += 1;
  }
  if (decoded > 0) {
    const auto n = static_cast<double>(decoded);
    stats.returns_per_packet /= n;
    stats.prefilter_pass_per_packet /= n;
    stats.roi_returns_per_packet /= n;
  }
  return stats;
}

}  // namespace lidarwx::bench
