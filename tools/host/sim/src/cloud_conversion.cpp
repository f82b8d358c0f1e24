#include "lidarwx/sim/cloud_conversion.hpp"

#include <cstdio>

#include "lidarwx/sim/packet_writer.hpp"
#include "lidarwx/sim/pcap_writer.hpp"
#include "lidarwx/sim/point_cloud.hpp"

namespace lidarwx::sim {
namespace {

/// Why a cloud yields nothing, for its one-line error.
std::string nothing_kept(const std::string& file, const PointCloud& cloud,
                         const ResampleStats& s, const ResampleConfig& c) {
  if (s.points == 0) {
    return file + ": no points" +
           (cloud.non_finite > 0 ? " (" + std::to_string(cloud.non_finite) + " non-finite)" : "");
  }
  char buf[320];
  std::snprintf(buf, sizeof buf,
                ": no point in the VLP-16's field of view: of %zu points, %zu lie more than "
                "%.2f deg from every VLP-16 beam (-15..+15 deg) and %zu outside %.2f..%.2f m",
                s.points, s.between_beams, c.elevation_tolerance_deg, s.out_of_range,
                c.min_range_m, c.max_range_m);
  return file + buf;
}

}  // namespace

bool convert_point_clouds(const ConversionSpec& spec, ConversionResult* result,
                          std::string* error) {
  *result = ConversionResult{};
  std::vector<std::string> files;
  if (!list_cloud_files(spec.inputs, &files, error)) {
    return false;
  }
  PointCloud cloud;
  if (!read_point_cloud(files.front(), &cloud, error)) {
    return false;
  }
  ResampleConfig config = spec.resample;
  if (spec.auto_intensity) {
    config.intensity_max = default_intensity_max(cloud);
  }
  if (!validate(config, error)) {
    return false;
  }
  PcapWriter pcap;  // removes its partial file on every early return
  if (!pcap.open(spec.output_path, error)) {
    return false;
  }
  PacketWriter packets(spec.mode, static_cast<std::uint8_t>(vlp16::ProductId::vlp16),
                       [&pcap](const std::uint8_t* p, std::size_t n, double t) {
                         return pcap.write(p, n, t);
                       });
  CloudResampler resampler(config, [&packets](const FiringGroup& g) { return packets.add(g); });
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (i > 0 && !read_point_cloud(files[i], &cloud, error)) {
      return false;
    }
    ResampleStats stats;
    if (!resampler.add_frame(cloud.points, &stats)) {
      *error = spec.output_path + ": write failed";
      return false;
    }
    if (stats.kept == 0) {
      *error = nothing_kept(files[i], cloud, stats, config);
      return false;
    }
    result->points += stats;
    result->non_finite += cloud.non_finite;
  }
  if (!resampler.finish()) {
    *error = spec.output_path + ": write failed";
    return false;
  }
  packets.finish();
  if (!pcap.commit(error)) {
    return false;
  }
  result->packets = packets.packets();
  result->frames = resampler.frames();
  result->files = files.size();
  result->intensity_max = config.intensity_max;
  return true;
}

}  // namespace lidarwx::sim
