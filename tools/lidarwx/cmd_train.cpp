// lidarwx train --data DIR --return-mode dual|strongest --out FILE.lwxm: the weather model.
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "lidarwx/train/training.hpp"

namespace lidarwx::cli {

vlp16::ReturnMode parse_model_mode(const std::string& mode) {
  return mode == "strongest" ? vlp16::ReturnMode::strongest
         : mode == "last"    ? vlp16::ReturnMode::last
                             : vlp16::ReturnMode::dual;
}

Command add_train_command(CLI::App& app) {
  struct Args {
    std::string data;
    std::string mode = "dual";
    std::string out;
    std::string classifier = "svm";
    std::string features = "best";
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "train", "Train the weather model (one-vs-rest linear SVM, C by grouped cross-validation) "
               "on the train split of DATASET_DIR/<mode>/frames.csv");
  cmd->add_option("--data", a->data, "Dataset folder from `lidarwx dataset build`")->required();
  cmd->add_option("--return-mode", a->mode, "Return mode of the frames and the model")
      ->check(CLI::IsMember({"dual", "strongest", "last"}))
      ->capture_default_str();
  cmd->add_option("--out", a->out, "Model file (.lwxm)")->required();
  cmd->add_option("--classifier", a->classifier,
                  "svm (liblinear, the paper's), softmax (multinomial logistic regression) or "
                  "best (softmax unless the SVM cross-validates more than one standard error "
                  "better)")
      ->check(CLI::IsMember({"svm", "softmax", "best"}))
      ->capture_default_str();
  cmd->add_option("--features", a->features,
                  "Features the class scores may use: all (every feature), isolated (the 18 "
                  "isolated-return counts), robust (the counts over all intensities, the "
                  "whole-revolution attenuation features, the relative intensity), or best "
                  "(each cross-validated; the simplest set within one standard error of the "
                  "best, in the order isolated, robust, all)")
      ->check(CLI::IsMember({"all", "isolated", "robust", "best"}))
      ->capture_default_str();
  return [a]() {
    std::vector<train::Frame> frames;
    std::string error;
    const std::string csv = a->data + "/" + a->mode + "/frames.csv";
    if (!train::read_frames(csv, &frames, &error)) {
      std::fprintf(stderr, "lidarwx train: %s\n", error.c_str());
      return 1;
    }
    frames = train::select_split(frames, "train");
    if (frames.empty()) {
      std::fprintf(stderr, "lidarwx train: %s: no complete training frames\n", csv.c_str());
      return 1;
    }
    const train::Classifier family = a->classifier == "softmax" ? train::Classifier::softmax
                                     : a->classifier == "best"  ? train::Classifier::best
                                                                : train::Classifier::svm;
    std::vector<train::FeatureSet> sets;  // empty: every set
    if (a->features == "all") sets = {train::FeatureSet::all};
    if (a->features == "isolated") sets = {train::FeatureSet::isolated_returns};
    if (a->features == "robust") sets = {train::FeatureSet::robust};
    const train::TrainResult result = train::train_model(frames, family, sets);
    std::printf("training frames: %zu, folds (sources): %zu\n", frames.size(),
                train::source_folds(frames).size());
    for (const train::CvScore& score : result.cv) {
      std::printf("%-8s %-7s C = %-6g  cross-validated mean IoU = %.4f +- %.4f\n",
                  train::to_string(score.features), train::to_string(score.classifier),
                  score.cost, score.mean_iou, score.standard_error);
    }
    std::printf("chosen: %s, %s features, C = %g\n", train::to_string(result.classifier),
                train::to_string(result.features), result.cost);
    std::printf("softmax temperature (out-of-fold likelihood): %.4f\n",
                result.float_model.temperature);
    std::printf("regression heads (log2 MOR in fog, rain rate in rain): %s\n",
                result.float_model.has_regression ? "fitted" : "not fitted (too few frames)");
    std::printf("clipped values in the fixed-point conversion: %u\n", result.clipped);
    const train::EvalResult check = train::evaluate(result.device, frames, &result.float_model);
    std::printf("training frames: fixed-point vs double decision agreement %zu/%zu, "
                "mean IoU %.4f\n", check.agreement, check.frames, check.device.mean_iou());
    if (!train::write_model_file(a->out, result.device,
                                 train::training_identity(parse_model_mode(a->mode)), &error)) {
      std::fprintf(stderr, "lidarwx train: %s\n", error.c_str());
      return 1;
    }
    std::printf("model written to %s\n", a->out.c_str());
    return 0;
  };
}

}  // namespace lidarwx::cli
