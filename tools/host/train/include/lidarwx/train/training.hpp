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
#include <iosfwd>
#include <string>
#include <vector>

#include "lidarwx/features.hpp"
#include "lidarwx/weather_model.hpp"

namespace lidarwx::train {

struct Frame {
  std::string source;
  std::string split;  ///< "train" or "test"
  WeatherClass cls = WeatherClass::clear;
  double mor_m = 0.0;      ///< fog frames: the simulated meteorological optical range
  double rain_mm_h = 0.0;  ///< rain frames: the simulated rain rate
  /// Sensor group of the source (frames.csv column `sensor`; "vlp16" when absent).
  std::string sensor = "vlp16";
  FeatureVector features{};
};

/// Complete frames of a frames.csv (incomplete rows skipped). False with *error on failure.
bool read_frames(const std::string& path, std::vector<Frame>* frames, std::string* error);
/// The same from a stream; `path` names it in errors (the fuzz target reads from memory).
bool read_frames(std::istream& in, const std::string& path, std::vector<Frame>* frames,
                 std::string* error);
/// Frames whose split equals `split`, in file order.
std::vector<Frame> select_split(const std::vector<Frame>& frames, const std::string& split);

/// Double-precision model: z_f = (x_f - mean_f) * inv_std_f, margin_c = w_c . z + b_c.
struct FloatModel {
  std::array<double, kFeatureCount> mean{};
  std::array<double, kFeatureCount> inv_std{};  ///< 0 for a constant feature
  std::array<double, kFeatureCount> max_abs{};  ///< training range, for the exponents
  std::array<std::array<double, kFeatureCount>, kClassCount> weight{};
  std::array<double, kClassCount> bias{};
  double temperature = 1.0;  ///< softmax(margin / T), fitted on out-of-fold margins
  /// Regression heads on the same z (weights, then the bias last); empty when not fitted.
  std::array<double, kFeatureCount + 1> log2_mor{};
  std::array<double, kFeatureCount + 1> rain_rate{};
  bool has_regression = false;
  /// Offsets from the point prediction to the 10th / 90th percentile (head units: log2 m,
  /// mm/h), low <= 0 <= high; zero when not fitted.
  double log2_mor_low = 0.0;
  double log2_mor_high = 0.0;
  double rain_low = 0.0;
  double rain_high = 0.0;
  bool has_intervals = false;
};

/// The features the class scores may use (the others get weight 0; the standardisation and
/// the regression heads always cover all of them).
enum class FeatureSet : std::uint8_t {
  /// The 18 isolated-return counts only: the weather evidence that does not depend on the
  /// scene. The simpler set, tried first.
  isolated_returns,
  /// Evidence that does not rest on one sensor's intensity calibration (feature version 4):
  /// the isolated counts over all intensities, the whole-revolution attenuation features
  /// and the ROI intensity relative to the frame's own reference.
  robust,
  /// The paper's 16 features and the 18 isolated-return counts: the set of feature
  /// version 3, without the version-4 additions.
  paper_isolated,
  all,  ///< every feature
  /// No intensity at all: the isolated counts per range bin over all intensities and the
  /// whole-revolution attenuation features of bands 0..2 (range percentiles, far shares).
  /// Band 3 (>= 8 deg) is left out: resampled 32-beam clouds empty it like a clear sky.
  /// A raw intensity byte is one sensor's calibration; this set cannot be moved by it.
  /// Not part of `best` (chosen explicitly; docs/model-card.md says why).
  intensity_free,
};
inline constexpr std::array<FeatureSet, 4> kFeatureSets = {
    FeatureSet::isolated_returns, FeatureSet::robust, FeatureSet::paper_isolated,
    FeatureSet::all};
const char* to_string(FeatureSet set);
bool uses(FeatureSet set, std::size_t feature);

/// Only the standardisation of `frames` (mean, 1/std, range): weights zero.
FloatModel standardisation_of(const std::vector<Frame>& frames);
/// Standardisation from `frames`, then liblinear with cost C on the features of `set`.
/// frames must not be empty.
FloatModel fit(const std::vector<Frame>& frames, double cost, FeatureSet set = FeatureSet::all);
/// Multinomial logistic regression with L2 cost C (weights only), class-balanced, on the
/// same standardisation: the device scores it exactly like the SVM.
FloatModel fit_softmax(const std::vector<Frame>& frames, double cost,
                       FeatureSet set = FeatureSet::all);

/// How the linear class scores are trained.
enum class Classifier : std::uint8_t {
  svm,      ///< liblinear one-vs-rest L2-loss SVM (the paper's)
  softmax,  ///< multinomial logistic regression
  best,     ///< softmax, unless the SVM cross-validates more than a standard error better
};
const char* to_string(Classifier classifier);

std::array<double, kClassCount> margins(const FloatModel& model, const FeatureVector& x);
WeatherClass predict(const FloatModel& model, const FeatureVector& x);  ///< ties: lower index

/// Confusion matrix, count[truth][predicted].
struct Confusion {
  std::array<std::array<std::size_t, kClassCount>, kClassCount> count{};
  void add(WeatherClass truth, WeatherClass predicted);
  Confusion& operator+=(const Confusion& other);  ///< pools the counts
  Confusion& operator-=(const Confusion& other);  ///< removes counts pooled before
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

inline constexpr std::array<double, 7> kCostGrid = {0.01, 0.1, 1.0, 10.0, 100.0, 1000.0, 10000.0};

/// Standardised feature f of x (0 for an invalid feature: it takes the mean).
double z_value(const FloatModel& model, const FeatureVector& x, std::size_t f);
/// Calibrated class probabilities softmax(margins / T).
std::array<double, kClassCount> probabilities(const FloatModel& model, const FeatureVector& x);

/// Temperature minimising the negative log-likelihood of softmax(margin / T) of the true
/// class (golden-section search on log T in [1/64, 64]).
double fit_temperature(const std::vector<std::array<double, kClassCount>>& margins,
                       const std::vector<WeatherClass>& truth);

/// Ridge least squares of log2(MOR) over the fog frames and of the rain rate over the rain
/// frames, on the model's standardised features of `set` (the others get weight exactly 0;
/// model->has_regression set when both fit).
void fit_regression(const std::vector<Frame>& frames, FloatModel* model,
                    FeatureSet set = FeatureSet::all);

// ---- intervals of the regression heads (interval.cpp) --------------------------------------

inline constexpr double kIntervalLowQuantile = 0.1;
inline constexpr double kIntervalHighQuantile = 0.9;

/// The p-quantile of values (linear interpolation between order statistics, as numpy's
/// default); 0 for an empty vector.
double quantile(std::vector<double> values, double p);

struct IntervalOffsets {
  double low = 0.0;   ///< min(kIntervalLowQuantile quantile of the residuals, 0)
  double high = 0.0;  ///< max(kIntervalHighQuantile quantile, 0)
};
/// Conformal offsets from residuals truth - predicted. Clamped so the point value is
/// always inside its interval.
IntervalOffsets interval_offsets(const std::vector<double>& residuals);

/// One held-out frame of a regression head: predicted by the head refitted without its source.
struct HeldOutEstimate {
  std::string source;
  double level = 0.0;      ///< the condition level of the frame (MOR m or rain mm/h)
  double truth = 0.0;      ///< in head units (log2 m or mm/h)
  double predicted = 0.0;  ///< same units
};

enum class HeadUnits : std::uint8_t { log2, linear };

/// Leave-one-source-out estimates of the log2(MOR) head (fog frames) and of the rain-rate
/// head (rain frames) on `model`'s standardisation. Sources with too few frames to refit
/// without them (fewer than kFeatureCount + 1 left) are left out.
/// `set`: the features the heads may use (the others get weight 0), as fit_regression.
std::vector<HeldOutEstimate> held_out_log2_mor(const std::vector<Frame>& frames,
                                               const FloatModel& model,
                                               FeatureSet set = FeatureSet::all);
std::vector<HeldOutEstimate> held_out_rain_rate(const std::vector<Frame>& frames,
                                                const FloatModel& model,
                                                FeatureSet set = FeatureSet::all);

/// Coverage of one condition level (or of all frames) and the median factor error of the
/// point value: max(t, p) / min(t, p) in linear units (rain clamped to >= kMinRainForFactor).
struct CoverageRow {
  double level = 0.0;  ///< MOR m or rain mm/h; 0 for the total
  std::size_t frames = 0;
  std::size_t covered = 0;  ///< truth within [predicted + low, predicted + high]
  double median_factor_error = 0.0;
  double coverage() const { return frames == 0 ? 0.0 : double(covered) / double(frames); }
};
inline constexpr double kMinRainForFactor = 0.1;  ///< mm/h
struct CoverageReport {
  CoverageRow total;
  std::vector<CoverageRow> levels;  ///< ascending level
};
/// Point and interval in linear units (m or mm/h) from head units.
double to_linear(HeadUnits units, double head_value);
/// Factor error max(t, p) / min(t, p) of linear values (both clamped to >= kMinRainForFactor).
double factor_error(double truth_linear, double predicted_linear);
/// Cross-conformal coverage: each source's held-out frames are judged with the offsets
/// fitted on the residuals of all the other sources, so no frame sees its own source.
CoverageReport cross_conformal_coverage(const std::vector<HeldOutEstimate>& estimates,
                                        HeadUnits units);
/// Coverage of given (truth, low, high, point) in linear units grouped by level.
struct IntervalSample {
  double level = 0.0;
  double truth = 0.0;
  double low = 0.0;
  double high = 0.0;
  double point = 0.0;
};
CoverageReport coverage_of(const std::vector<IntervalSample>& samples);

/// Interval offsets of both heads from all held-out residuals (model->has_intervals set
/// when both heads have estimates), and the cross-conformal reports of both.
void fit_intervals(const std::vector<Frame>& frames, FloatModel* model,
                   CoverageReport* mor_report, CoverageReport* rain_report,
                   FeatureSet set = FeatureSet::all);

/// Expected calibration error: |accuracy - confidence| weighted over `bins` equal-width
/// confidence bins.
double expected_calibration_error(const std::vector<double>& confidence,
                                  const std::vector<bool>& correct, std::size_t bins = 10);

/// The paper's kNN baseline (k nearest training frames in standardised feature space,
/// Euclidean, majority vote, ties to the nearest neighbour's class).
class KnnClassifier {
 public:
  KnnClassifier(const std::vector<Frame>& training, std::size_t k);
  WeatherClass predict(const FeatureVector& x) const;

 private:
  FloatModel scaling_;
  std::vector<std::array<double, kFeatureCount>> z_;
  std::vector<WeatherClass> cls_;
  std::size_t k_;
};

struct CvScore {
  Classifier classifier = Classifier::svm;
  double cost = 0.0;
  double mean_iou = 0.0;        ///< pooled over all validation folds
  double standard_error = 0.0;  ///< of mean_iou: jackknife over the folds (sources)
  FeatureSet features = FeatureSet::all;
};

/// Index in cv of the model to ship, by the one-standard-error rule: the family is softmax
/// unless the SVM's best beats softmax's best by more than softmax's standard error; then,
/// of that family's entries within one standard error of its best, the simplest: the
/// smaller feature set (kFeatureSets order), then the smallest C. cv must not be empty.
std::size_t choose_model(const std::vector<CvScore>& cv);

/// Jackknife standard error of the pooled mean IoU over folds: the spread of the pooled score
/// with one fold's validation frames left out. Deterministic; 0 with fewer than two folds.
double jackknife_standard_error(const std::vector<Confusion>& fold_confusions);

/// How the novelty tables are fitted and calibrated (docs/model-card.md, "Not assessable").
struct NoveltyOptions {
  double diagonal_shrinkage = 0.1;  ///< Sigma -> (1 - a) Sigma + a diag(Sigma)
  double ridge = 0.05;              ///< + ridge * I, in standardised units
  double quantile = 0.999;          ///< of the out-of-fold distances
  double margin = 1.0;              ///< threshold = quantile * margin
  double range_margin_fraction = 0.1;  ///< z range widened by this share of its span
  double range_margin_z = 2.0;         ///< and by this many standard deviations
};

/// What fit_novelty measured (distances are d^2 in standardised units).
struct NoveltyReport {
  std::size_t used_features = 0;  ///< the features the class heads use
  std::size_t oof_frames = 0;
  double oof_quantile = 0.0;
  double oof_max = 0.0;
  double threshold = 0.0;
  std::size_t oof_above_threshold = 0;  ///< out-of-fold frames that would be not assessable
  std::uint32_t clipped = 0;
};

struct TrainResult {
  std::vector<CvScore> cv;
  Classifier classifier = Classifier::svm;  ///< the family chosen (never `best`)
  FeatureSet features = FeatureSet::all;     ///< the feature set chosen
  double cost = 0.0;  ///< chosen C (smallest within one standard error of the best mean IoU)
  FloatModel float_model;
  LinearWeatherModel device{};
  std::uint32_t clipped = 0;  ///< values saturated by quantize_weight in the conversion
  NoveltyReport novelty;      ///< the novelty tables of `device`
  CoverageReport mor_coverage;   ///< leave-one-source-out, cross-conformal (fit_intervals)
  CoverageReport rain_coverage;
};

/// Grouped CV over kCostGrid and `sets` (kFeatureSets when empty), then the final model on
/// all frames. frames must not be empty. The regression heads use every feature, or with
/// `regression_on_class_features` only the chosen class set (an intensity-free model then
/// reads no intensity anywhere).
TrainResult train_model(const std::vector<Frame>& frames,
                        Classifier classifier = Classifier::svm,
                        const std::vector<FeatureSet>& sets = {},
                        bool regression_on_class_features = false);

/// The device's standardised features z (Q16.16) of one frame.
std::array<std::int32_t, kFeatureCount> device_z(const LinearWeatherModel& model,
                                                  const FeatureVector& features);

/// Fills model->novelty from the frames (Gaussians per class over the features the class
/// heads use, threshold from leave-one-source-out distances). The classes must be set.
NoveltyReport fit_novelty(const std::vector<Frame>& frames, LinearWeatherModel* model,
                          const NoveltyOptions& options = {});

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
  double ece = 0.0;            ///< of the device confidence (10 bins)
  /// What the status reports, rows truth: columns clear, rain, fog for assessable frames and
  /// a last column for not-assessable ones (issue 12's goals count those apart). The
  /// confusion matrix above still counts their argmax class: it measures the classifier.
  std::array<std::array<std::size_t, kClassCount + 1>, kClassCount> reported{};
  /// Frames of this true class the novelty check called not assessable.
  std::size_t not_assessable(std::size_t truth) const { return reported[truth][kClassCount]; }
  /// Mean absolute error of the device estimates per condition level: fog frames by MOR
  /// (estimate in m, when the frame was called fog) and rain frames by rate (mm/h, when
  /// called rain). key = the simulated MOR or rate.
  std::vector<std::pair<double, double>> mor_mae;   ///< (MOR, MAE m), ascending
  std::vector<std::pair<double, double>> rain_mae;  ///< (rate, MAE mm/h), ascending
  /// The errors above and these intervals count assessable frames only: a not-assessable
  /// frame carries no MOR or rain rate.
  /// Device intervals on the frames called right (model with kHeadIntervals only).
  CoverageReport mor_coverage;
  CoverageReport rain_coverage;
  std::int64_t max_score_error_q32 = 0;  ///< |device margin - double margin| max, Q32.32
  std::size_t agreement = 0;   ///< frames where the float reference decides the same
  std::size_t frames = 0;
  std::uint32_t clipped = 0;   ///< feature saturations in quantize_features
  /// Where the errors are: per "source condition" group (e.g. "veloview_20hz rain 15"),
  /// how many of the group's frames were called each class. Sorted by name.
  struct GroupResult {
    std::string group;
    WeatherClass truth = WeatherClass::clear;
    std::array<std::size_t, kClassCount> called{};
  };
  std::vector<GroupResult> groups;
};
/// One group held out: a model trained on every other group's frames, scored on its own.
struct GroupHoldout {
  std::string group;
  std::size_t train_frames = 0;
  Confusion confusion;  ///< on the held-out group's frames (double-precision decisions)
};
/// Leave-one-sensor-out: per sensor group (first-seen order), the classifier of `family`
/// (svm or softmax) with cost C on `set`, fitted on the frames of all other groups.
/// Groups with no other group to train on are left out.
std::vector<GroupHoldout> leave_one_sensor_out(const std::vector<Frame>& frames,
                                               Classifier family, double cost, FeatureSet set);

/// Device-path evaluation; `reference` (may be null) gives the float agreement.
EvalResult evaluate(const LinearWeatherModel& model, const std::vector<Frame>& frames,
                    const FloatModel* reference);

/// The confusion matrix as a PNG with `title` on top. False with *error on failure.
bool write_confusion_png(const std::string& path, const Confusion& confusion,
                         const std::string& title, std::string* error);

/// Float model equivalent to a device model (for the agreement check of a model file).
FloatModel to_float(const LinearWeatherModel& model);

}  // namespace lidarwx::train
