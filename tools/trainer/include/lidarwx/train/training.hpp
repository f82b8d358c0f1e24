// Host training and evaluation of the weather model (lidarwx train / lidarwx eval).
//
// Frames come from the frames.csv of `lidarwx dataset build`. Training standardises every
// feature over the training frames (invalid features take the mean), fits a one-vs-rest
// L2-regularised L2-loss linear SVM (liblinear, bias on, class weights inversely
// proportional to class frequency), picks C by cross-validation grouped by source
// (leave-one-source-out, criterion mean IoU), retrains on all frames and converts the
// result to the device's fixed-point LinearWeatherModel. Everything is deterministic.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lidarwx/features.hpp"
#include "lidarwx/weather_model.hpp"

namespace lidarwx::train {

struct Frame {
  std::string source;
  std::string split;  ///< "train" or "test"
  WeatherClass cls = WeatherClass::clear;
  FeatureVector features{};
};

/// Complete frames of a frames.csv (incomplete rows skipped). False with *error on failure.
bool read_frames(const std::string& path, std::vector<Frame>* frames, std::string* error);
/// Frames whose split equals `split`, in file order.
std::vector<Frame> select_split(const std::vector<Frame>& frames, const std::string& split);

/// Double-precision model: z_f = (x_f - mean_f) * inv_std_f, margin_c = w_c . z + b_c.
struct FloatModel {
  std::array<double, kFeatureCount> mean{};
  std::array<double, kFeatureCount> inv_std{};  ///< 0 for a constant feature
  std::array<double, kFeatureCount> max_abs{};  ///< training range, for the exponents
  std::array<std::array<double, kFeatureCount>, kClassCount> weight{};
  std::array<double, kClassCount> bias{};
};

/// Standardisation from `frames`, then liblinear with cost C. frames must not be empty.
FloatModel fit(const std::vector<Frame>& frames, double cost);
std::array<double, kClassCount> margins(const FloatModel& model, const FeatureVector& x);
WeatherClass predict(const FloatModel& model, const FeatureVector& x);  ///< ties: lower index

/// Confusion matrix, count[truth][predicted].
struct Confusion {
  std::array<std::array<std::size_t, kClassCount>, kClassCount> count{};
  void add(WeatherClass truth, WeatherClass predicted);
  std::size_t samples(std::size_t c) const;  ///< frames whose truth is c
  double tpr(std::size_t c) const;
  double fpr(std::size_t c) const;           ///< FP / (FP + TN)
  double iou(std::size_t c) const;           ///< TP / (TP + FP + FN)
  double mean_iou() const;                   ///< over classes with TP + FP + FN > 0
};

/// Leave-one-source-out folds: indices into frames, one fold per source (first-seen order).
struct Fold {
  std::string source;
  std::vector<std::size_t> train;
  std::vector<std::size_t> validation;
};
std::vector<Fold> source_folds(const std::vector<Frame>& frames);

inline constexpr std::array<double, 5> kCostGrid = {0.01, 0.1, 1.0, 10.0, 100.0};

struct CvScore {
  double cost = 0.0;
  double mean_iou = 0.0;  ///< pooled over all validation folds
};

struct TrainResult {
  std::vector<CvScore> cv;
  double cost = 0.0;  ///< chosen C (best mean IoU, ties to the smaller C)
  FloatModel float_model;
  LinearWeatherModel device{};
  std::uint32_t clipped = 0;  ///< values saturated by quantize_weight in the conversion
};

/// Grouped CV over kCostGrid, then the final model on all frames. frames must not be empty.
TrainResult train_model(const std::vector<Frame>& frames);

/// Fixed-point model from a float model (calibration log2(e), no regression heads).
LinearWeatherModel to_device(const FloatModel& model, std::uint32_t* clipped);

/// Identity of a model trained here: vlp16, the return mode, default ROI, paper counting.
ModelIdentity training_identity(vlp16::ReturnMode mode);
/// serialize_model into a file. False with *error on failure.
bool write_model_file(const std::string& path, const LinearWeatherModel& model,
                      const ModelIdentity& identity, std::string* error);
/// parse_model of a file; *error holds the ModelCheck text (or the I/O error) on failure.
bool read_model_file(const std::string& path, const ModelIdentity& expected,
                     LinearWeatherModel* model, std::string* error);

struct EvalResult {
  Confusion device;            ///< quantize_features + classify
  std::size_t agreement = 0;   ///< frames where the float reference decides the same
  std::size_t frames = 0;
  std::uint32_t clipped = 0;   ///< feature saturations in quantize_features
};
/// Device-path evaluation; `reference` (may be null) gives the float agreement.
EvalResult evaluate(const LinearWeatherModel& model, const std::vector<Frame>& frames,
                    const FloatModel* reference);

/// Float model equivalent to a device model (for the agreement check of a model file).
FloatModel to_float(const LinearWeatherModel& model);

}  // namespace lidarwx::train
