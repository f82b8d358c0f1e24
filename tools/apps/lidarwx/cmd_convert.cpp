// lidarwx convert INPUT... --out FILE.pcap [--return-mode dual|strongest|last] [--rpm R]
//   [--elevation-tolerance DEG] [--sensor-x/-y/-z M] [--intensity-max auto|V]
//   [--min-range M] [--max-range M]
// Point clouds of another sensor (KITTI .bin, CSV, PCD) resampled to VLP-16 packets, one
// revolution per file (docs/convert.md). The work is sim::convert_point_clouds'; this is
// the command line.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "commands.hpp"
#include "lidarwx/sim/cloud_conversion.hpp"

namespace lidarwx::cli {

namespace {
struct ConvertArgs {
  std::string return_mode = "dual";
  std::string intensity_max = "auto";
  sim::ConversionSpec spec;
};

vlp16::ReturnMode parse_mode(const std::string& m) {
  return m == "strongest" ? vlp16::ReturnMode::strongest
         : m == "last"    ? vlp16::ReturnMode::last
                          : vlp16::ReturnMode::dual;
}
}  // namespace

Command add_convert_command(CLI::App& app) {
  auto a = std::make_shared<ConvertArgs>();
  sim::ResampleConfig& r = a->spec.resample;
  CLI::App* sub = app.add_subcommand(
      "convert", "Resample point clouds of another sensor (KITTI .bin, CSV, PCD; one file or "
                 "directory entry per revolution) to VLP-16 packets (docs/convert.md)");
  sub->add_option("INPUT", a->spec.inputs, "Point-cloud files or directories (sorted by name)")
      ->required();
  sub->add_option("--out", a->spec.output_path, "Output pcap")->required();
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
    sim::ConversionSpec spec = a->spec;
    spec.mode = parse_mode(a->return_mode);
    spec.auto_intensity = a->intensity_max == "auto";
    if (!spec.auto_intensity) {
      char* end = nullptr;
      spec.resample.intensity_max = std::strtod(a->intensity_max.c_str(), &end);
      if (end == a->intensity_max.c_str() || *end != '\0' || !(spec.resample.intensity_max > 0.0)) {
        std::fprintf(stderr, "lidarwx convert: --intensity-max must be auto or a positive number\n");
        return 2;
      }
    }
    std::string error;
    if (!sim::validate(spec.resample, &error)) {  // the options first: a usage error exits 2
      std::fprintf(stderr, "lidarwx convert: %s\n", error.c_str());
      return 2;
    }
    sim::ConversionResult result;
    if (!sim::convert_point_clouds(spec, &result, &error)) {
      std::fprintf(stderr, "lidarwx convert: %s\n", error.c_str());
      return 1;
    }
    const sim::ResampleStats& p = result.points;
    std::fprintf(stderr,
                 "%s: %llu packets (%s), %u complete frames at %.0f rpm from %zu files; points: "
                 "%zu read, %zu kept (%zu of them in an empty neighbouring firing), %zu between "
                 "beams (tolerance %.2f deg), %zu out of range, %zu in a firing kept for another "
                 "beam, %zu non-finite; intensity 0..%g -> 0..255 (%s), %zu clamped\n",
                 spec.output_path.c_str(), static_cast<unsigned long long>(result.packets),
                 a->return_mode.c_str(), result.frames, spec.resample.rpm, result.files, p.points,
                 p.kept, p.filled, p.between_beams, spec.resample.elevation_tolerance_deg,
                 p.out_of_range, p.other_beam + p.echoes_overflow, result.non_finite,
                 result.intensity_max, spec.auto_intensity ? "auto" : "given",
                 p.intensity_clamped);
    return 0;
  };
}

}  // namespace lidarwx::cli
