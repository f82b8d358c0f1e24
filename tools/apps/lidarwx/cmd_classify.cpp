// lidarwx classify FILE [--model M]: one CSV row per frame with the device model's decision.
#include <cinttypes>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "default_models.hpp"
#include "lidarwx/linux/model_file.hpp"
#include "pipeline_options.hpp"
#include "recording_run.hpp"

namespace lidarwx::cli {

Command add_classify_command(CLI::App& app) {
  struct Args {
    std::string file;
    std::string model;
    PipelineOptions pipeline;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "classify", "Classify every frame of a recording with the device model; CSV on stdout "
                  "(default: the shipped model for the recording's return mode)");
  cmd->add_option("FILE", a->file, "pcap, pcapng or raw 1206-byte payload file")->required();
  cmd->add_option("--model", a->model, "Model file (.lwxm) instead of the shipped default");
  add_pipeline_options(*cmd, a->pipeline, true);
  return [a]() {
    PipelineConfig config;
    std::string error;
    if (!make_config(a->pipeline, &config, &error)) {
      std::fprintf(stderr, "lidarwx classify: %s\n", error.c_str());
      return 1;
    }
    std::vector<std::uint8_t> file_bytes;
    if (!a->model.empty()) {
      if (!host::read_model_bytes(a->model, &file_bytes, &error)) {
        std::fprintf(stderr, "lidarwx classify: %s\n", error.c_str());
        return 1;
      }
    }
    // The model is chosen at the first frame, when the return mode and sensor are known.
    LinearWeatherModel loaded{};
    const LinearWeatherModel* model = nullptr;
    bool failed = false;
    std::printf("frame,start_time,complete,class,confidence,p_clear,p_rain,p_fog,"
                "score_clear,score_rain,score_fog,mor_m,rain_mm_h,mor_low_m,mor_high_m,"
                "rain_low_mm_h,rain_high_mm_h,assessable,novelty_reason,novelty_distance,"
                "novelty_feature\n");
    RunCallbacks callbacks;
    callbacks.on_frame = [&](const FrameResult& r) {
      if (failed) {
        return;
      }
      if (model == nullptr) {
        ModelIdentity identity;
        identity.sensor = r.info.sensor;
        identity.return_mode = r.info.return_mode;
        identity.roi = config.roi;
        identity.dual_counting = config.dual_counting;
        if (a->model.empty()) {
          model = default_model(identity);
          if (model == nullptr) {
            error = std::string("no shipped model for ") + to_string(identity.sensor) + " " +
                    vlp16::to_string(identity.return_mode) +
                    " with these ROI and counting settings: pass --model";
            failed = true;
            return;
          }
        } else {
          const ModelCheck check =
              parse_model(file_bytes.data(), file_bytes.size(), identity, &loaded);
          if (check != ModelCheck::ok) {
            error = host::model_check_error(a->model, check, file_bytes.size());
            failed = true;
            return;
          }
          model = &loaded;
        }
      }
      QuantizedFeatures q;
      quantize_features(r.features, *model, q, nullptr);
      const WeatherDecision d = classify(q, *model);
      const std::int64_t us = r.info.start_time_us;
      std::printf("%" PRIu32 ",%" PRId64 ".%06" PRId64 ",%d,%s,%.4f,%.4f,%.4f,%.4f,%.6f,%.6f,%.6f,",
                  r.info.index, us / 1000000, (us % 1000000 + 1000000) % 1000000,
                  r.info.complete ? 1 : 0,
                  to_string(d.novelty.assessable ? d.cls : WeatherClass::not_assessable),
                  d.confidence_q16 / 65536.0,
                  d.probability_q16[0] / 65536.0, d.probability_q16[1] / 65536.0,
                  d.probability_q16[2] / 65536.0, static_cast<double>(d.score[0]) / 4294967296.0,
                  static_cast<double>(d.score[1]) / 4294967296.0,
                  static_cast<double>(d.score[2]) / 4294967296.0);
      if (d.cls == WeatherClass::fog && d.mor_m > 0) {
        std::printf("%" PRId32, d.mor_m);
      }
      std::printf(",");
      if (d.novelty.assessable && d.cls == WeatherClass::rain &&
          (model->regression_heads & kHeadRainRate) != 0) {
        std::printf("%.2f", d.rain_rate_q8 / 256.0);
      }
      // The 10th..90th percentile interval next to the point value (empty without one).
      const bool intervals = (model->regression_heads & kHeadIntervals) != 0;
      if (intervals && d.cls == WeatherClass::fog && d.mor_m > 0) {
        std::printf(",%" PRId32 ",%" PRId32 ",,", d.mor_low_m, d.mor_high_m);
      } else if (intervals && d.novelty.assessable && d.cls == WeatherClass::rain) {
        std::printf(",,,%.2f,%.2f", d.rain_low_q8 / 256.0, d.rain_high_q8 / 256.0);
      } else {
        std::printf(",,,,");
      }
      std::printf(",%d,%s,%.3f,%s\n", d.novelty.assessable ? 1 : 0, to_string(d.novelty.reason),
                  d.novelty.distance_q16 / 65536.0,
                  feature_name(static_cast<Feature>(d.novelty.feature)));
    };
    RunSummary summary;
    if (!run_recording(a->file, capture_options(a->pipeline), config, callbacks, &summary,
                       &error)) {
      std::fprintf(stderr, "lidarwx classify: %s\n", error.c_str());
      return 1;
    }
    if (failed) {
      std::fprintf(stderr, "lidarwx classify: %s\n", error.c_str());
      return 1;
    }
    std::fprintf(stderr, "%s: %s\n", a->file.c_str(), summary_line(summary).c_str());
    return 0;
  };
}

}  // namespace lidarwx::cli
