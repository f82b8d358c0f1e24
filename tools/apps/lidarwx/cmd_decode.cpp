// lidarwx decode FILE [--frame N] [--format table|csv]: one row per decoded return.
#include <cinttypes>
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "pipeline_options.hpp"
#include "recording_run.hpp"

namespace lidarwx::cli {

namespace {
struct DecodeArgs {
  std::string file;
  long long frame = -1;
  std::string format = "table";
  PipelineOptions pipeline;
};
}  // namespace

Command add_decode_command(CLI::App& app) {
  auto args = std::make_shared<DecodeArgs>();
  CLI::App* sub = app.add_subcommand(
      "decode", "Print decoded points: frame, x, y, z, distance (m), azimuth, elevation (deg), "
                "laser, echo (1 strongest/single, 2 last, 3 both), intensity");
  sub->add_option("FILE", args->file, "pcap, pcapng or raw 1206-byte payload file")->required();
  sub->add_option("--frame", args->frame, "Print only this frame index")->check(integer_in(0, 4294967295LL));
  sub->add_option("--format", args->format, "table or csv")
      ->check(CLI::IsMember({"table", "csv"}))
      ->capture_default_str();
  add_pipeline_options(*sub, args->pipeline, false);
  return [args]() {
    PipelineConfig config;
    std::string error;
    if (!make_config(args->pipeline, &config, &error)) {
      std::fprintf(stderr, "lidarwx decode: %s\n", error.c_str());
      return 1;
    }
    const bool csv = args->format == "csv";
    if (csv) {
      std::printf("frame,x,y,z,distance,azimuth,elevation,laser,echo,intensity\n");
    } else {
      std::printf("%6s %9s %9s %9s %9s %8s %9s %5s %4s %9s\n", "frame", "x", "y", "z",
                  "distance", "azimuth", "elevation", "laser", "echo", "intensity");
    }
    RunCallbacks callbacks;
    const long long wanted = args->frame;
    callbacks.on_point = [csv, wanted](std::uint32_t frame, const Point& p) {
      if (wanted >= 0 && static_cast<long long>(frame) != wanted) {
        return;
      }
      const char* fmt = csv ? "%" PRIu32 ",%.3f,%.3f,%.3f,%.3f,%.2f,%.2f,%u,%u,%u\n"
                            : "%6" PRIu32 " %9.3f %9.3f %9.3f %9.3f %8.2f %9.2f %5u %4u %9u\n";
      std::printf(fmt, frame, p.x_mm / 1000.0, p.y_mm / 1000.0, p.z_mm / 1000.0,
                  p.distance_mm / 1000.0, p.azimuth_cdeg / 100.0, p.elevation_cdeg / 100.0,
                  unsigned{p.laser}, unsigned{p.echo}, unsigned{p.intensity});
    };
    RunSummary summary;
    if (!run_recording(args->file, capture_options(args->pipeline), config, callbacks, &summary,
                       &error)) {
      std::fprintf(stderr, "lidarwx decode: %s\n", error.c_str());
      return 1;
    }
    if (wanted >= 0 && wanted >= static_cast<long long>(summary.counters.frames)) {
      std::fprintf(stderr, "lidarwx decode: --frame %lld: %s has frames 0..%lld only\n", wanted,
                   args->file.c_str(), static_cast<long long>(summary.counters.frames) - 1);
      return 1;
    }
    std::fprintf(stderr, "%s: %s\n", args->file.c_str(), summary_line(summary).c_str());
    return 0;
  };
}

}  // namespace lidarwx::cli
