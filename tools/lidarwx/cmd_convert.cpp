// lidarwx convert INPUT... --out FILE.pcap [--return-mode dual|strongest|last] [--rpm R]
//   [--elevation-tolerance DEG] [--sensor-x/-y/-z M] [--intensity-max auto|V]
//   [--min-range M] [--max-range M]
// Point clouds of another sensor (KITTI .bin, CSV, PCD) resampled to VLP-16 packets, one
// revolution per file (docs/convert.md). The work is sim::CloudResampler's; this is the CLI.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "lidarwx/sim/cloud_resampler.hpp"
#include "lidarwx/sim/packet_writer.hpp"
#include "lidarwx/sim/pcap_writer.hpp"
#include "lidarwx/sim/point_cloud.hpp"

namespace lidarwx::cli {

namespace {
struct ConvertArgs {
  std::vector<std::string> inputs;
  std::string out;
  std::string return_mode = "dual";
  std::string intensity_max = "auto";
  sim::ResampleConfig resample;
};

vlp16::ReturnMode parse_mode(const std::string& m) {
  return m == "strongest" ? vlp16::ReturnMode::strongest
         : m == "last"    ? vlp16::ReturnMode::last
                          : vlp16::ReturnMode::dual;
}

int fail(const std::string& message) {
  std::fprintf(stderr, "lidarwx convert: %s\n", message.c_str());
  return 1;
}

/// Why a cloud yields nothing, for its one-line error.
std::string nothing_kept(const std::string& file, const sim::PointCloud& cloud,
                         const sim::ResampleStats& s, const sim::ResampleConfig& c) {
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

Command add_convert_command(CLI::App& app) {
  auto a = std::make_shared<ConvertArgs>();
  sim::ResampleConfig& r = a->resample;
  CLI::App* sub = app.add_subcommand(
      "convert", "Resample point clouds of another sensor (KITTI .bin, CSV, PCD; one file or "
                 "directory entry per revolution) to VLP-16 packets (docs/convert.md)");
  sub->add_option("INPUT", a->inputs, "Point-cloud files or directories (sorted by name)")
      ->required();
  sub->add_option("--out", a->out, "Output pcap")->required();
  sub->add_option("--return-mode", a->return_mode, "Output return mode")
      ->check(CLI::IsMember({"dual", "strongest", "last"}))
      ->capture_default_str();
  sub->add_option("--rpm", r.rpm, "Spin rate, 300..1200: one file per revolution")
      ->check(CLI::Range(300.0, 1200.0))
      ->capture_default_str();
  sub->add_option("--elevation-tolerance", r.elevation_tolerance_deg,
                  "Keep points within this many degrees of a VLP-16 beam, (0, 1]")
      ->check(CLI::Range(0.001, 1.0))
      ->capture_default_str();
  sub->add_option("--sensor-x", r.sensor_x_m, "VLP-16 position in the input's frame, x (m)")
      ->capture_default_str();
  sub->add_option("--sensor-y", r.sensor_y_m, "... y (m)")->capture_default_str();
  sub->add_option("--sensor-z", r.sensor_z_m, "... z (m)")->capture_default_str();
  sub->add_option("--intensity-max", a->intensity_max,
                  "Input intensity that maps to 255 (linear from 0); auto: 1 for KITTI, else "
                  "1 if the first file's intensities lie in 0..1, else 255")
      ->capture_default_str();
  sub->add_option("--min-range", r.min_range_m, "Drop points nearer than this (m)")
      ->capture_default_str();
  sub->add_option("--max-range", r.max_range_m, "Drop points beyond this (m)")
      ->capture_default_str();
  return [a]() {
    sim::ResampleConfig config = a->resample;
    const bool auto_intensity = a->intensity_max == "auto";
    if (!auto_intensity) {
      char* end = nullptr;
      config.intensity_max = std::strtod(a->intensity_max.c_str(), &end);
      if (end == a->intensity_max.c_str() || *end != '\0' || !(config.intensity_max > 0.0)) {
        std::fprintf(stderr, "lidarwx convert: --intensity-max must be auto or a positive number\n");
        return 2;
      }
    }
    std::string error;
    if (!sim::validate(config, &error)) {  // the options first: a usage error exits 2
      std::fprintf(stderr, "lidarwx convert: %s\n", error.c_str());
      return 2;
    }
    std::vector<std::string> files;
    if (!sim::list_cloud_files(a->inputs, &files, &error)) {
      return fail(error);
    }
    sim::PointCloud cloud;
    if (!sim::read_point_cloud(files.front(), &cloud, &error)) {
      return fail(error);
    }
    if (auto_intensity) {
      config.intensity_max = sim::default_intensity_max(cloud);
    }
    sim::PcapWriter pcap;
    if (!pcap.open(a->out, &error)) {
      return fail(error);
    }
    sim::PacketWriter packets(parse_mode(a->return_mode),
                              static_cast<std::uint8_t>(vlp16::ProductId::vlp16),
                              [&pcap](const std::uint8_t* p, std::size_t n, double t) {
                                return pcap.write(p, n, t);
                              });
    sim::CloudResampler resampler(config,
                                  [&packets](const sim::FiringGroup& g) { return packets.add(g); });
    sim::ResampleStats total;
    std::size_t non_finite = 0;
    for (std::size_t i = 0; i < files.size(); ++i) {
      if (i > 0 && !sim::read_point_cloud(files[i], &cloud, &error)) {
        return fail(error);
      }
      sim::ResampleStats stats;
      if (!resampler.add_frame(cloud.points, &stats)) {
        return fail(a->out + ": write failed");
      }
      if (stats.kept == 0) {
        return fail(nothing_kept(files[i], cloud, stats, config));
      }
      total += stats;
      non_finite += cloud.non_finite;
    }
    if (!resampler.finish()) {
      return fail(a->out + ": write failed");
    }
    packets.finish();
    if (!pcap.commit(&error)) {
      return fail(error);
    }
    std::fprintf(stderr,
                 "%s: %llu packets (%s), %u complete frames at %.0f rpm from %zu files; points: %zu read, "
                 "%zu kept (%zu of them in an empty neighbouring firing), %zu between beams "
                 "(tolerance %.2f deg), %zu out of range, %zu in a firing kept for another beam, "
                 "%zu non-finite; intensity 0..%g -> 0..255 (%s), "
                 "%zu clamped\n",
                 a->out.c_str(), static_cast<unsigned long long>(packets.packets()),
                 a->return_mode.c_str(), resampler.frames(), config.rpm, files.size(),
                 total.points, total.kept, total.filled, total.between_beams, config.elevation_tolerance_deg,
                 total.out_of_range, total.other_beam + total.echoes_overflow, non_finite,
                 config.intensity_max, auto_intensity ? "auto" : "given", total.intensity_clamped);
    return 0;
  };
}

}  // namespace lidarwx::cli
