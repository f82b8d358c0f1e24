// lidarwx eval --model FILE.lwxm --data DIR: the paper's table on the test split.
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "lidarwx/train/training.hpp"

namespace lidarwx::cli {

vlp16::ReturnMode parse_model_mode(const std::string& mode);  // cmd_train.cpp

Command add_eval_command(CLI::App& app) {
  struct Args {
    std::string model;
    std::string data;
    std::string mode = "dual";
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "Classify the test split of DATASET_DIR/<mode>/frames.csv on the device path "
              "and print per-class TPR, FPR, miss rate, IoU and the confusion matrix");
  cmd->add_option("--model", a->model, "Model file from `lidarwx train`")->required();
  cmd->add_option("--data", a->data, "Dataset folder from `lidarwx dataset build`")->required();
  cmd->add_option("--return-mode", a->mode, "Return mode of the frames (the model must match)")
      ->check(CLI::IsMember({"dual", "strongest", "last"}))
      ->capture_default_str();
  return [a]() {
    LinearWeatherModel model{};
    std::string error;
    if (!train::read_model_file(a->model, train::training_identity(parse_model_mode(a->mode)),
                                &model, &error)) {
      std::fprintf(stderr, "lidarwx eval: %s\n", error.c_str());
      return 1;
    }
    std::vector<train::Frame> frames;
    const std::string csv = a->data + "/" + a->mode + "/frames.csv";
    if (!train::read_frames(csv, &frames, &error)) {
      std::fprintf(stderr, "lidarwx eval: %s\n", error.c_str());
      return 1;
    }
    frames = train::select_split(frames, "test");
    const train::FloatModel reference = train::to_float(model);
    const train::EvalResult r = train::evaluate(model, frames, &reference);
    const train::Confusion& m = r.device;
    std::printf("test frames: %zu (%s)\n", r.frames, csv.c_str());
    std::printf("%-6s %8s %8s %8s %8s %8s\n", "class", "samples", "TPR", "FPR", "miss", "IoU");
    for (std::size_t c = 0; c < kClassCount; ++c) {
      std::printf("%-6s %8zu %8.4f %8.4f %8.4f %8.4f\n", to_string(static_cast<WeatherClass>(c)),
                  m.samples(c), m.tpr(c), m.fpr(c), 1.0 - m.tpr(c), m.iou(c));
    }
    std::printf("mean IoU: %.4f\n", m.mean_iou());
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
    std::printf("fixed-point vs double decision agreement: %zu/%zu; clipped features: %u\n",
                r.agreement, r.frames, r.clipped);
    return 0;
  };
}

}  // namespace lidarwx::cli
