// lidarwx features FILE [ROI options] [--format table|csv]: one row per frame.
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "commands.hpp"
#include "pipeline_options.hpp"
#include "recording_run.hpp"

namespace lidarwx::cli {

namespace {
struct FeaturesArgs {
  std::string file;
  std::string format = "table";
  bool complete_only = false;
  PipelineOptions pipeline;
};

void print_time(std::int64_t us, bool csv) {
  const std::int64_t sec = us / 1000000;
  const std::int64_t frac = std::llabs(us % 1000000);
  std::printf(csv ? "%s%" PRId64 ".%06" PRId64 : "%s%10" PRId64 ".%06" PRId64,
              (us < 0 && sec == 0) ? "-" : "", sec, frac);
}
}  // namespace

Command add_features_command(CLI::App& app) {
  auto args = std::make_shared<FeaturesArgs>();
  CLI::App* sub = app.add_subcommand(
      "features", "Print the ROI features per frame (docs/features.md); empty = undefined");
  sub->add_option("FILE", args->file, "pcap, pcapng or raw 1206-byte payload file")->required();
  sub->add_option("--format", args->format, "table or csv")
      ->check(CLI::IsMember({"table", "csv"}))
      ->capture_default_str();
  sub->add_flag("--complete-only", args->complete_only, "Skip incomplete frames");
  add_pipeline_options(*sub, args->pipeline, true);
  return [args]() {
    PipelineConfig config;
    std::string error;
    if (!make_config(args->pipeline, &config, &error)) {
      std::fprintf(stderr, "lidarwx features: %s\n", error.c_str());
      return 1;
    }
    const bool csv = args->format == "csv";
    const char* sep = csv ? "," : " ";
    std::printf(csv ? "frame,start_time,coverage,complete" : "%6s %17s %8s %8s", "frame",
                "start_time", "coverage", "complete");
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      std::printf(csv ? "%s%s" : "%s%14s", sep, feature_name(static_cast<Feature>(f)));
    }
    std::printf(csv ? ",packets,missing_packets\n" : " %7s %7s\n", "packets", "missing");
    RunCallbacks callbacks;
    const bool complete_only = args->complete_only;
    callbacks.on_frame = [csv, sep, complete_only](const FrameResult& r) {
      if (complete_only && !r.info.complete) {
        return;
      }
      std::printf(csv ? "%" PRIu32 "," : "%6" PRIu32 " ", r.info.index);
      print_time(r.info.start_time_us, csv);
      std::printf(csv ? ",%.4f,%d" : " %8.4f %8d", r.info.coverage_cdeg / 36000.0,
                  r.info.complete ? 1 : 0);
      for (std::size_t f = 0; f < kFeatureCount; ++f) {
        const Feature feature = static_cast<Feature>(f);
        if (r.features.valid(feature)) {
          std::printf(csv ? "%s%.10g" : "%s%14.6g", sep, r.features[feature]);
        } else {
          std::printf(csv ? "%s" : "%s%14s", sep, "");
        }
      }
      std::printf(csv ? ",%" PRIu32 ",%" PRIu32 "\n" : " %7" PRIu32 " %7" PRIu32 "\n",
                  r.info.packets, r.info.missing_packets);
    };
    RunSummary summary;
    if (!run_recording(args->file, capture_options(args->pipeline), config, callbacks, &summary,
                       &error)) {
      std::fprintf(stderr, "lidarwx features: %s\n", error.c_str());
      return 1;
    }
    std::fprintf(stderr, "%s: %s\n", args->file.c_str(), summary_line(summary).c_str());
    return 0;
  };
}

}  // namespace lidarwx::cli
