// Point-cloud files of another sensor to a VLP-16 pcap: the readers (point_cloud.hpp), the
// resampler (cloud_resampler.hpp), the packet writer and the pcap writer in one call. What
// `lidarwx convert` runs (docs/convert.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lidarwx/sim/cloud_resampler.hpp"
#include "lidarwx/vlp16_packet.hpp"

namespace lidarwx::sim {

struct ConversionSpec {
  std::vector<std::string> inputs;  ///< files or directories; one file per revolution
  std::string output_path;          ///< pcap, written through PATH.partial
  vlp16::ReturnMode mode = vlp16::ReturnMode::dual;
  ResampleConfig resample{};
  /// Take resample.intensity_max from default_intensity_max(first file) instead.
  bool auto_intensity = true;
};

struct ConversionResult {
  std::uint64_t packets = 0;
  std::uint32_t frames = 0;  ///< revolutions written: complete frames when decoded
  std::size_t files = 0;
  ResampleStats points{};
  std::size_t non_finite = 0;
  double intensity_max = 0.0;  ///< the scale used
};

/// False with a one-line *error "FILE: reason" (the input or output at fault) and no
/// output file when an input is bad, a file yields no point in the VLP-16's field of view,
/// or the output cannot be written. The configuration must pass validate().
bool convert_point_clouds(const ConversionSpec& spec, ConversionResult* result,
                          std::string* error);

}  // namespace lidarwx::sim
