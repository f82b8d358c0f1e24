// Packet sets shared by the Google Benchmark target and the callgrind driver, so that both
// measure exactly the same inputs (docs/performance.md).
//
//   real        tests/data/einride_strongest_400pkts.bin: 400 recorded VLP-16 payloads,
//               strongest return, 10 Hz (about 5.3 revolutions).
//   dense_full  400 synthetic dual-return packets at 600 rpm (about 2.7 revolutions):
//               all 384 records non-zero, last and strongest distances always distinct
//               (384 returns per packet), ranges 2-60 m varying per laser and azimuth.
//   dense_roi   400 synthetic dual-return packets whose azimuths all lie within +-2 deg of
//               straight ahead, ranges 3-19 m: every one of the 384 returns is inside the
//               default ROI (x in [0, 20] m, |y| <= 1.5 m). The worst case.
//
// Host code only (std::vector, std::string): never part of the device library.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lidarwx/sensor_pipeline.hpp"
#include "lidarwx/vlp16_packet.hpp"
#include "support/packet_builder.hpp"

namespace lidarwx::bench {

using test::Packet;

enum class Case : std::uint8_t { real, dense_full, dense_roi };

inline constexpr Case kAllCases[] = {Case::real, Case::dense_full, Case::dense_roi};

/// "real", "dense_full", "dense_roi".
const char* case_name(Case c);
/// Parses a case name; false if unknown.
bool parse_case(const std::string& name, Case* out);

/// A cyclic packet set: after its last packet, the set is replayed with every timestamp
/// advanced by `replay_shift_us` (restamp()), so time keeps increasing and the pipeline
/// never sees a regression; frames keep rolling without a re-configuration.
struct PacketSet {
  std::vector<Packet> packets;
  std::uint32_t replay_shift_us = 0;
};

/// Number of packets in each set.
inline constexpr std::size_t kSetPackets = 400;

/// Path of the recording: $LIDARWX_RECORDING if set, else the tree's tests/data file.
std::string default_recording_path();

/// Builds the set of one case. For `real`, reads the recording at `recording_path`;
/// an unreadable or malformed file gives an empty set and a message in *error.
PacketSet make_set(Case c, const std::string& recording_path, std::string* error);

/// Adds `shift_us` (mod one hour) to the timestamp of every packet.
void restamp(std::vector<Packet>& packets, std::uint32_t shift_us);

/// `count` packets: the set, then restamped copies of it, back to back.
std::vector<Packet> make_sequence(const PacketSet& set, std::size_t count);

/// The configuration every measurement uses: the defaults (auto-detected sensor,
/// return mode from the packet, default ROI, cut at 180 deg).
PipelineConfig bench_config();

/// The floor: reads every byte of the packet and returns their sum. Defined out of line
/// (in its own translation unit, no LTO) so it is called like process_datagram().
std::uint32_t read_every_byte(const std::uint8_t* data, std::size_t size);

/// What a set contains, counted with the decoder and the default ROI (not timed).
struct SetStats {
  double returns_per_packet = 0.0;    ///< non-zero returns the decoder reports
  double prefilter_pass_per_packet = 0.0;  ///< returns that survive the 1-degree prefilter
  double roi_returns_per_packet = 0.0;     ///< returns inside the ROI box
  std::size_t rejected_packets = 0;        ///< packets that failed check_data_packet
};
SetStats describe(const PacketSet& set);

}  // namespace lidarwx::bench
