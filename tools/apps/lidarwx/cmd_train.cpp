// lidarwx train --data DIR --return-mode dual|strongest --out FILE.lwxm: the weather model.
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "coverage_table.hpp"
#include "default_models.hpp"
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
    std::string regression_features = "all";
    bool novelty_only = false;
    train::NoveltyOptions novelty{};
    std::string group_by;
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
                  "whole-revolution attenuation features, the relative intensity), paper-isolated "
                  "(the paper's 16 and the 18 isolated counts: feature version 3's set), or "
                  "best (each cross-validated; the simplest set within one standard error of "
                  "the best, in the order isolated, robust, paper-isolated, all); or "
                  "intensity-free (no intensity: the counts over all intensities and the "
                  "attenuation features of bands 0..2; never chosen by best)")
      ->check(CLI::IsMember({"all", "isolated", "robust", "paper-isolated", "intensity-free", "best"}))
      ->capture_default_str();
  cmd->add_option("--regression-features", a->regression_features,
                  "Features the MOR and rain-rate heads may use: all, or class (the chosen class "
                  "set only; with intensity-free no head reads intensity)")
      ->check(CLI::IsMember({"all", "class"}))
      ->capture_default_str();
  cmd->add_flag("--novelty-only", a->novelty_only,
                 "Keep the shipped model's scaling and heads for this return mode and fit only "
                 "the novelty block on the training frames (minutes instead of a retraining)");
  cmd->add_option("--novelty-quantile", a->novelty.quantile,
                  "Quantile of the out-of-fold novelty distances the threshold starts from")
      ->check(CLI::Range(0.5, 1.0))->capture_default_str();
  cmd->add_option("--novelty-margin", a->novelty.margin,
                  "Threshold = quantile x this margin")
      ->check(CLI::Range(1.0, 100.0))->capture_default_str();
  cmd->add_option("--novelty-range-margin", a->novelty.range_margin_fraction,
                  "Feature range widened by this share of its training span on each side")
      ->check(CLI::Range(0.0, 100.0))->capture_default_str();
  cmd->add_option("--group-by", a->group_by,
                  "sensor: also print leave-one-sensor-out scores (the chosen classifier, "
                  "features and C refitted on every sensor group of both splits but one, "
                  "scored on the group held out)")
      ->check(CLI::IsMember({"sensor"}));
  return [a]() {
    std::vector<train::Frame> frames;
    std::string error;
    const std::string csv = a->data + "/" + a->mode + "/frames.csv";
    if (!train::read_frames(csv, &frames, &error)) {
      std::fprintf(stderr, "lidarwx train: %s\n", error.c_str());
      return 1;
    }
    const std::vector<train::Frame> all_frames = frames;
    frames = train::select_split(frames, "train");
    if (frames.empty()) {
      std::fprintf(stderr, "lidarwx train: %s: no complete training frames\n", csv.c_str());
      return 1;
    }
    if (a->novelty_only) {
      const ModelIdentity identity = train::training_identity(parse_model_mode(a->mode));
      const LinearWeatherModel* shipped = default_model(identity);
      if (shipped == nullptr) {
        std::fprintf(stderr, "lidarwx train: no shipped model for this return mode\n");
        return 1;
      }
      LinearWeatherModel model = *shipped;
      const train::NoveltyReport nov = train::fit_novelty(frames, &model, a->novelty);
      std::printf("novelty: %zu features, out-of-fold d^2 quantile %.2f, max %.2f, threshold "
                  "%.2f; out-of-fold frames above it: %zu/%zu; clipped %u\n",
                  nov.used_features, nov.oof_quantile, nov.oof_max, nov.threshold,
                  nov.oof_above_threshold, nov.oof_frames, nov.clipped);
      if (!train::write_model_file(a->out, model, identity, &error)) {
        std::fprintf(stderr, "lidarwx train: %s\n", error.c_str());
        return 1;
      }
      std::printf("model written to %s\n", a->out.c_str());
      return 0;
    }
    const train::Classifier family = a->classifier == "softmax" ? train::Classifier::softmax
                                     : a->classifier == "best"  ? train::Classifier::best
                                                                : train::Classifier::svm;
    std::vector<train::FeatureSet> sets;  // empty: every set
    if (a->features == "all") sets = {train::FeatureSet::all};
    if (a->features == "isolated") sets = {train::FeatureSet::isolated_returns};
    if (a->features == "robust") sets = {train::FeatureSet::robust};
    if (a->features == "paper-isolated") sets = {train::FeatureSet::paper_isolated};
    if (a->features == "intensity-free") sets = {train::FeatureSet::intensity_free};
    train::TrainResult result =
        train::train_model(frames, family, sets, a->regression_features == "class");
    result.novelty = train::fit_novelty(frames, &result.device, a->novelty);  // the options given
    std::printf("training frames: %zu, folds (sources): %zu\n", frames.size(),
                train::source_folds(frames).size());
    for (const train::CvScore& score : result.cv) {
      std::printf("%-14s %-7s C = %-6g  cross-validated mean IoU = %.4f +- %.4f\n",
                  train::to_string(score.features), train::to_string(score.classifier),
                  score.cost, score.mean_iou, score.standard_error);
    }
    std::printf("chosen: %s, %s features, C = %g\n", train::to_string(result.classifier),
                train::to_string(result.features), result.cost);
    std::printf("softmax temperature (out-of-fold likelihood): %.4f\n",
                result.float_model.temperature);
    std::printf("regression heads (log2 MOR in fog, rain rate in rain): %s\n",
                result.float_model.has_regression ? "fitted" : "not fitted (too few frames)");
    if (result.float_model.has_intervals) {
      std::printf("interval offsets: log2(MOR) %+.3f .. %+.3f, rain rate %+.2f .. %+.2f mm/h\n",
                  result.float_model.log2_mor_low, result.float_model.log2_mor_high,
                  result.float_model.rain_low, result.float_model.rain_high);
      print_coverage_table("fog MOR, leave-one-source-out", "m", result.mor_coverage);
      print_coverage_table("rain rate, leave-one-source-out", "mm/h", result.rain_coverage);
    }
    std::printf("clipped values in the fixed-point conversion: %u\n", result.clipped);
    const train::NoveltyReport& nov = result.novelty;
    std::printf("novelty: %zu features, out-of-fold d^2 quantile %.2f, max %.2f, threshold "
                "%.2f; out-of-fold frames above it: %zu/%zu; clipped %u\n",
                nov.used_features, nov.oof_quantile, nov.oof_max, nov.threshold,
                nov.oof_above_threshold, nov.oof_frames, nov.clipped);
    const train::EvalResult check = train::evaluate(result.device, frames, &result.float_model);
    std::printf("training frames: fixed-point vs double decision agreement %zu/%zu, "
                "mean IoU %.4f\n", check.agreement, check.frames, check.device.mean_iou());
    if (a->group_by == "sensor") {
      std::printf("leave-one-sensor-out (train on the other groups, both splits):\n");
      std::printf("%-22s %8s %8s %9s %8s %8s %8s\n", "held-out sensor", "frames", "trained",
                  "mean IoU", "TPR clr", "TPR rain", "TPR fog");
      for (const train::GroupHoldout& g : train::leave_one_sensor_out(
               all_frames, result.classifier, result.cost, result.features)) {
        std::size_t n = 0;
        for (std::size_t c = 0; c < kClassCount; ++c) n += g.confusion.samples(c);
        std::printf("%-22s %8zu %8zu %9.4f %8.4f %8.4f %8.4f\n", g.group.c_str(), n,
                    g.train_frames, g.confusion.mean_iou(), g.confusion.tpr(0),
                    g.confusion.tpr(1), g.confusion.tpr(2));
      }
    }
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
