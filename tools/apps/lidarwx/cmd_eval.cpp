// lidarwx eval --model FILE.lwxm --data DIR: the paper's table on the test split, for the
// device SVM and the kNN baseline, plus calibration and regression errors.
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "coverage_table.hpp"
#include "lidarwx/train/training.hpp"

namespace lidarwx::cli {

vlp16::ReturnMode parse_model_mode(const std::string& mode);  // cmd_train.cpp

namespace {

void print_table(const char* name, const train::Confusion& m) {
  std::printf("\n%s\n%-6s %8s %8s %8s %8s %8s\n", name, "class", "samples", "TPR", "FPR", "miss",
              "IoU");
  for (std::size_t c = 0; c < kClassCount; ++c) {
    std::printf("%-6s %8zu %8.4f %8.4f %8.4f %8.4f\n", to_string(static_cast<WeatherClass>(c)),
                m.samples(c), m.tpr(c), m.fpr(c), 1.0 - m.tpr(c), m.iou(c));
  }
  std::printf("mean IoU: %.4f   (FPR = FP / (FP + TN); miss = 1 - TPR, the paper's \"FPR\")\n",
              m.mean_iou());
  std::printf("confusion (rows truth, columns predicted):\n%-6s", "");
  for (std::size_t p = 0; p < kClassCount; ++p) {
    std::printf(" %8s", to_string(static_cast<WeatherClass>(p)));
  }
  std::printf("\n");
  for (std::size_t t = 0; t < kClassCount; ++t) {
    std::printf("%-6s", to_string(static_cast<WeatherClass>(t)));
    for (std::size_t p = 0; p < kClassCount; ++p) {
      std::printf(" %8zu", m.count[t][p]);
    }
    std::printf("\n");
  }
}

// Only the groups with an error: "source condition level: wrong/frames (called ...)".
void print_errors_by_group(const train::EvalResult& r) {
  std::printf("errors by source and condition (groups with no error left out):\n");
  std::size_t shown = 0;
  for (const train::EvalResult::GroupResult& g : r.groups) {
    std::size_t frames = 0;
    for (const std::size_t n : g.called) frames += n;
    const std::size_t right = g.called[static_cast<std::size_t>(g.truth)];
    if (right == frames) {
      continue;
    }
    std::printf("  %-36s %3zu/%-3zu wrong, called", g.group.c_str(), frames - right, frames);
    for (std::size_t c = 0; c < kClassCount; ++c) {
      if (g.called[c] != 0 && c != static_cast<std::size_t>(g.truth)) {
        std::printf(" %s %zu", to_string(static_cast<WeatherClass>(c)), g.called[c]);
      }
    }
    std::printf("\n");
    ++shown;
  }
  if (shown == 0) {
    std::printf("  none\n");
  }
}

}  // namespace

Command add_eval_command(CLI::App& app) {
  struct Args {
    std::string model;
    std::string data;
    std::string mode = "dual";
    std::string png;
    std::size_t k = 10;
    double fog_max_mor = 0.0;    // 0: every fog level
    double rain_min_rate = 0.0;  // 0: every rain rate
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "Classify the test split of DATASET_DIR/<mode>/frames.csv on the device path "
              "and with the kNN baseline; print per-class TPR, FPR, miss rate, IoU, the "
              "confusion matrix, the calibration error and the MOR and rain-rate errors");
  cmd->add_option("--model", a->model, "Model file from `lidarwx train`")->required();
  cmd->add_option("--data", a->data, "Dataset folder from `lidarwx dataset build`")->required();
  cmd->add_option("--return-mode", a->mode, "Return mode of the frames (the model must match)")
      ->check(CLI::IsMember({"dual", "strongest", "last"}))
      ->capture_default_str();
  cmd->add_option("--png", a->png, "Write the device confusion matrix to this PNG");
  cmd->add_option("--fog-max-mor", a->fog_max_mor,
                  "Evaluate only fog frames with MOR <= this (m); e.g. 60 for the paper's "
                  "chamber fog (20-60 m)");
  cmd->add_option("--rain-min-rate", a->rain_min_rate,
                  "Evaluate only rain frames with a rate >= this (mm/h); e.g. 55 for the "
                  "paper's chamber rain");
  cmd->add_option("--knn", a->k, "k of the kNN baseline (trained on the train split)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  return [a]() {
    LinearWeatherModel model{};
    std::string error;
    if (!train::read_model_file(a->model, train::training_identity(parse_model_mode(a->mode)),
                                &model, &error)) {
      std::fprintf(stderr, "lidarwx eval: %s\n", error.c_str());
      return 1;
    }
    std::vector<train::Frame> all;
    const std::string csv = a->data + "/" + a->mode + "/frames.csv";
    if (!train::read_frames(csv, &all, &error)) {
      std::fprintf(stderr, "lidarwx eval: %s\n", error.c_str());
      return 1;
    }
    std::vector<train::Frame> frames;
    for (const train::Frame& f : train::select_split(all, "test")) {
      const bool fog_kept = f.cls != WeatherClass::fog || a->fog_max_mor <= 0.0 ||
                            f.mor_m <= a->fog_max_mor;
      const bool rain_kept = f.cls != WeatherClass::rain || f.rain_mm_h >= a->rain_min_rate;
      if (fog_kept && rain_kept) {
        frames.push_back(f);
      }
    }
    const std::vector<train::Frame> training = train::select_split(all, "train");
    if (frames.empty() || training.empty()) {
      std::fprintf(stderr, "lidarwx eval: %s: needs complete frames in both splits\n",
                   csv.c_str());
      return 1;
    }
    const train::FloatModel reference = train::to_float(model);
    const train::EvalResult r = train::evaluate(model, frames, &reference);
    std::printf("test frames: %zu (%s), training frames for kNN: %zu\n", r.frames, csv.c_str(),
                training.size());
    print_table("linear model (SVM or softmax), fixed point on the device path", r.device);
    std::printf("fixed-point vs double decision agreement: %zu/%zu (%.2f %%); largest score "
                "error %.3g; clipped features: %u\n",
                r.agreement, r.frames, 100.0 * static_cast<double>(r.agreement) /
                                           static_cast<double>(r.frames),
                static_cast<double>(r.max_score_error_q32) / 4294967296.0, r.clipped);
    std::printf("expected calibration error of the confidence (10 bins): %.4f\n", r.ece);
    std::printf("not assessable (novelty check): %zu/%zu frames (truth clear %zu, rain %zu, "
                "fog %zu)\n", r.not_assessable(0) + r.not_assessable(1) + r.not_assessable(2),
                r.frames, r.not_assessable(0), r.not_assessable(1), r.not_assessable(2));
    // What the CAN status sees; the tables above score the argmax, the classifier alone.
    std::printf("reported with the novelty check (rows truth; errors and intervals below: "
                "assessable frames only):\n%-6s %8s %8s %8s %15s\n", "", "clear", "rain", "fog",
                "not_assessable");
    for (std::size_t t = 0; t < kClassCount; ++t) {
      std::printf("%-6s %8zu %8zu %8zu %15zu\n", to_string(static_cast<WeatherClass>(t)),
                  r.reported[t][0], r.reported[t][1], r.reported[t][2], r.not_assessable(t));
    }
    for (const auto& [mor, mae] : r.mor_mae) {
      std::printf("fog MOR %5g m: mean absolute error of the MOR estimate %7.1f m\n", mor, mae);
    }
    for (const auto& [rate, mae] : r.rain_mae) {
      std::printf("rain %4g mm/h: mean absolute error of the rain-rate estimate %6.1f mm/h\n",
                  rate, mae);
    }
    if ((model.regression_heads & kHeadIntervals) != 0) {
      print_coverage_table("fog MOR (assessable frames called fog)", "m", r.mor_coverage);
      print_coverage_table("rain rate (assessable frames called rain)", "mm/h", r.rain_coverage);
    }
    print_errors_by_group(r);
    const train::KnnClassifier knn(training, a->k);
    train::Confusion knn_confusion;
    for (const train::Frame& frame : frames) {
      knn_confusion.add(frame.cls, knn.predict(frame.features));
    }
    char title[64];
    std::snprintf(title, sizeof title, "kNN baseline, k = %zu, double precision", a->k);
    print_table(title, knn_confusion);
    if (!a->png.empty()) {
      char caption[96];
      std::snprintf(caption, sizeof caption, "%s mean IoU %.1f%%", a->mode.c_str(),
                    100.0 * r.device.mean_iou());
      if (!train::write_confusion_png(a->png, r.device, caption, &error)) {
        std::fprintf(stderr, "lidarwx eval: %s\n", error.c_str());
        return 1;
      }
      std::printf("\nconfusion matrix written to %s\n", a->png.c_str());
    }
    return 0;
  };
}

}  // namespace lidarwx::cli
