// Device-side fixed-point linear weather model: clear / rain / fog from the kFeatureCount
// features of one frame, a calibrated confidence, and optional regression heads (MOR in fog, rain
// rate in rain). The weights are trained on the host (liblinear, one-vs-rest); this file only
// evaluates them. Byte layout of a model file: docs/model-format.md.
//
// Pipeline: FeatureVector (double) --quantize_features--> QuantizedFeatures (int32)
//           --classify--> WeatherDecision. quantize_features() is the only double -> fixed
//           step; classify() is integer only. No heap, no exceptions, O(kFeatureCount * 5) per
//           frame.
//
// Scaling and overflow behaviour (all shifts are rounding shifts, round half up:
// (v >> s) + ((v >> (s - 1)) & 1); >> of a negative value is arithmetic, as on every
// supported compiler):
//
//  * Feature f, quantised:  x_q = round(x * 2^e_f), e_f = FeatureScaling::exponent in
//    [-32, 32], round half away from zero, saturated to int32 (each saturation counted).
//    The host picks e_f so that the training range fits int32 with margin.
//    Invalid features take FeatureScaling::fill_q (same format; usually the training mean).
//  * Standardised:  z_f = (x - mu_f) * s_f in Q16.16 (int32),
//      z_q = sat(rshift(int64(x_q - mean_q) * scale_q, shift_f), +-kZLimitQ16)
//    with mean_q in the x_q format, shift_f in [0, 62] and
//      scale_q = round(s_f * 2^(16 - e_f + shift_f))   (int32).
//    |x_q - mean_q| < 2^32 and |scale_q| <= 2^31, so the int64 product is < 2^63.
//    z is saturated to +-128.0 (kZLimitQ16 = 2^23); each saturation is counted in
//    WeatherDecision::saturated_features.
//  * Linear head (a class or a regression output): weights w_q and bias b_q are int32 in
//    Q15.16 (|w| < 32768, step 2^-16 = kWeightFracBits). The int64 accumulator in Q32.32:
//      acc = (int64(b_q) << 16) + sum_f int64(w_q[f]) * z_q[f]
//    |w_q * z_q| <= 2^31 * 2^23 = 2^54, 34 terms < 2^59.1, bias <= 2^47: |acc| < 2^60,
//    so the accumulator cannot overflow (static_assert in weather_model.cpp).
//  * Calibration (softmax over the three class margins, base 2): per class
//      l_c = sat32(rshift(sat32(rshift(score_c, 16)) * calibration_q16[c], 16))   (Q16, bits)
//    i.e. calibration_q16[c] = round(log2(e) / T_c * 2^16) for a temperature T_c; the
//    margin is saturated to +-32768 before the product (< 2^62).
//      p_c = 2^(l_c - l_max) / sum_j 2^(l_j - l_max)
//    2^-u comes from a 257-entry constexpr Q2.30 table of 2^(-i/256) with linear
//    interpolation (relative error < 2^-20). probability_q16[c] = round(p_c * 2^16),
//    saturated to 65535; the three sum to 65536 +- 2 (65535 when one class takes all).
//  * Regression heads use the same Q32.32 accumulator:
//      log2(MOR / 1 m) -> clamped to [0, 20] -> mor_m = round(2^y) (1 m ... 1048576 m),
//      rain rate in mm/h -> rain_rate_q8 = round(y * 256) clamped to [0, 65535].
//  * Intervals (10th..90th percentile, RegressionIntervals): the head's output y before the
//    clamp plus a low and a high offset in the head's format (log2 m in Q15.16 for MOR,
//    mm/h in Q15.16 for rain), then clamped and converted exactly as the point value; the
//    offsets satisfy low <= 0 <= high, so low <= point <= high always.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "lidarwx/features.hpp"
#include "lidarwx/novelty_detector.hpp"
#include "lidarwx/roi.hpp"
#include "lidarwx/sensor_model.hpp"
#include "lidarwx/status.hpp"
#include "lidarwx/vlp16_packet.hpp"

namespace lidarwx {

/// The model's classes are clear, rain and fog (kClassCount, indexes of its tables);
/// not_assessable is what the status reports for frames unlike the training data
/// (novelty_detector.hpp), never a class of the model.
enum class WeatherClass : std::uint8_t { clear = 0, rain = 1, fog = 2, not_assessable = 3 };
inline constexpr std::size_t kClassCount = 3;
inline constexpr std::size_t kReportedClassCount = kClassCount + 1;  ///< with not_assessable
static_assert(kNoveltyClassCount == kClassCount, "one novelty Gaussian per class");
const char* to_string(WeatherClass cls);

inline constexpr int kWeightFracBits = 16;           ///< weights, biases: Q15.16
inline constexpr int kZFracBits = 16;                ///< standardised features: Q16.16
inline constexpr std::int32_t kZLimitQ16 = 1 << 23;  ///< |z| saturates at 128.0
inline constexpr int kScoreFracBits = kWeightFracBits + kZFracBits;  ///< scores: Q32.32
inline constexpr int kMinFeatureExponent = -32;
inline constexpr int kMaxFeatureExponent = 32;
inline constexpr int kMaxScaleShift = 62;
inline constexpr std::int32_t kMaxLog2MorQ16 = 20 << 16;  ///< MOR <= 2^20 m

/// Standardisation of one feature (formats: see the header comment).
struct FeatureScaling {
  std::int8_t exponent = 0;  ///< e_f: x_q = round(x * 2^e_f)
  std::uint8_t shift = 16;   ///< shift_f of the scale product, 0..62
  std::int32_t mean_q = 0;   ///< mu_f in the x_q format
  std::int32_t scale_q = 0;  ///< round(s_f * 2^(16 - e_f + shift_f))
  std::int32_t fill_q = 0;   ///< x_q used for an invalid feature (e.g. the training mean)
};

/// One linear output: acc = bias + w . z in Q32.32.
struct LinearHead {
  std::array<std::int32_t, kFeatureCount> weight_q16{};  ///< Q15.16
  std::int32_t bias_q16 = 0;                             ///< Q15.16
};

/// Bits of LinearWeatherModel::regression_heads.
inline constexpr std::uint8_t kHeadLog2Mor = 1U << 0;
inline constexpr std::uint8_t kHeadRainRate = 1U << 1;
/// The model carries RegressionIntervals for its heads (requires both heads).
inline constexpr std::uint8_t kHeadIntervals = 1U << 2;

/// Offsets from the point prediction to the 10th and 90th percentiles of the truth,
/// estimated on the host from out-of-fold residuals (docs/model-card.md, "Intervals").
/// All Q15.16 in the head's own units; low <= 0 <= high (tables_in_range()).
struct RegressionIntervals {
  std::int32_t log2_mor_low_q16 = 0;   ///< log2(MOR / 1 m) offset of the 10th percentile
  std::int32_t log2_mor_high_q16 = 0;  ///< ... of the 90th percentile
  std::int32_t rain_low_q16 = 0;       ///< mm/h offset of the 10th percentile
  std::int32_t rain_high_q16 = 0;      ///< ... of the 90th percentile
};

/// The tables of a model but its novelty block (the members of LinearWeatherModel without
/// `novelty`): a CompiledModel holds them next to a view of its packed novelty tables.
struct LinearWeatherCore {
  std::array<FeatureScaling, kFeatureCount> scaling{};
  std::array<LinearHead, kClassCount> classes{};            ///< indexed by WeatherClass
  std::array<std::int32_t, kClassCount> calibration_q16{};  ///< log2(e) / T_c, Q15.16
  std::uint8_t regression_heads = 0;  ///< kHeadLog2Mor | kHeadRainRate | kHeadIntervals
  LinearHead log2_mor{};              ///< log2(MOR / 1 m), evaluated when the class is fog
  LinearHead rain_rate{};             ///< mm/h, evaluated when the class is rain
  RegressionIntervals intervals{};    ///< used when regression_heads has kHeadIntervals
};

/// Constant tables of a model, as a model file holds them: the core and the novelty tables
/// of every feature. A literal aggregate: firmware may write `constexpr LinearWeatherModel
/// kModel = {{core...}, novelty};` and keep it in flash; the generated model headers use
/// the smaller CompiledModel (the core and packed novelty tables).
struct LinearWeatherModel : LinearWeatherCore {
  NoveltyModel novelty{};  ///< whether a frame is assessable at all
};

/// True when every exponent, shift and head flag lies in its documented range.
/// And the novelty tables pass novelty_in_range().
bool tables_in_range(const LinearWeatherModel& model);
bool tables_in_range(const LinearWeatherCore& model, const NoveltyView& novelty);

/// Features in their per-feature Q formats (x_q), invalid ones replaced by fill_q.
struct QuantizedFeatures {
  std::array<std::int32_t, kFeatureCount> x_q{};
};

/// round(value * 2^frac_bits) saturated to int32 (NaN -> 0). frac_bits is clamped to
/// [-62, 62]. Each saturation or NaN adds one to *clipped (saturating; clipped may be null).
/// For the host to build models, and the double -> fixed step of quantize_features().
std::int32_t quantize_weight(double value, int frac_bits, std::uint32_t* clipped);

/// x_q of every feature (fill_q where the valid bit is clear); *clipped, an optional counter
/// (null: not counted), counts saturated values. Time: O(kFeatureCount).
/// A LinearWeatherModel converts to its core.
void quantize_features(const FeatureVector& features, const LinearWeatherCore& model,
                       QuantizedFeatures& out, std::uint32_t* clipped);

struct WeatherDecision {
  /// The class of the largest score (ties to the lower index), as the paper decides. A
  /// frame whose confidence is low still carries its class: the status layer decides what
  /// such a frame may do (HysteresisConfig::min_confidence_q16).
  WeatherClass cls = WeatherClass::clear;
  std::array<std::int64_t, kClassCount> score{};  ///< margins, Q32.32
  std::uint16_t confidence_q16 = 0;               ///< probability_q16[cls]
  std::array<std::uint16_t, kClassCount> probability_q16{};
  std::int32_t mor_m = 0;          ///< meteorological optical range; 0 unless fog + head
  std::uint16_t rain_rate_q8 = 0;  ///< mm/h in Q8.8; 0 unless rain + head
  /// 10th..90th percentile interval, same units; 0 unless the value and kHeadIntervals.
  std::int32_t mor_low_m = 0;
  std::int32_t mor_high_m = 0;
  std::uint16_t rain_low_q8 = 0;
  std::uint16_t rain_high_q8 = 0;
  std::uint8_t saturated_features = 0;  ///< z values that hit +-128.0
  /// Whether the frame resembles the training data. When not assessable, cls is still the
  /// argmax (for diagnostics) but confidence_q16, mor_m and rain_rate_q8 are 0: the frame
  /// is evidence for no class (the status layer counts it towards NotAssessable).
  NoveltyResult novelty{};
};

/// Standardised feature f in Q16.16 (saturated; *saturated incremented when it was).
std::int32_t standardize(std::int32_t x_q, const FeatureScaling& scaling, std::uint8_t* saturated);

/// Integer-only evaluation of the model, with the novelty checks (novelty_detector.hpp).
/// Time: O(kFeatureCount * 5) plus the novelty's O(kFeatureCount^2 * 3 / 2), stack only.
WeatherDecision classify(const QuantizedFeatures& features, const LinearWeatherModel& model);
/// The same with the novelty tables from a view (for a view of the same tables, the same
/// decision): how a CompiledModel is evaluated.
WeatherDecision classify(const QuantizedFeatures& features, const LinearWeatherCore& model,
                         const NoveltyView& novelty);

/// Softmax of the calibrated margins (see the header comment) in Q0.16.
std::array<std::uint16_t, kClassCount> calibrated_probabilities(
    const std::array<std::int64_t, kClassCount>& score, const LinearWeatherCore& model);

/// 2^(-u / 65536) in Q2.30 for u >= 0 (0 when u >= 31 * 65536). Table + interpolation.
std::uint32_t exp2_neg_q30(std::uint32_t u_q16);

// ---- model file ---------------------------------------------------------------------------

/// What a model was trained for; a model is used only with the same pipeline settings.
struct ModelIdentity {
  SensorModel sensor = SensorModel::vlp16;
  vlp16::ReturnMode return_mode = vlp16::ReturnMode::strongest;
  RoiBox roi{};
  DualCounting dual_counting = DualCounting::paper;
  std::uint16_t feature_version = kFeatureDefinitionVersion;
};

/// A model with the identity it was trained for, paired once where the model is made (a
/// generated model header, `lidarwx model-header`; or a model file read against its
/// identity), so that no caller pairs tables with an identity by hand. Generated images
/// are constexpr and live in flash.
struct ModelImage {
  ModelIdentity identity{};
  LinearWeatherModel tables{};
};

/// A model compiled into flash by a generated model header (`lidarwx model-header`): the
/// same decisions as the ModelImage of its file, but the novelty tables only for the
/// features the model uses (PackedNovelty, which the header defines next to it; the view
/// points there). CyclicTask takes either.
struct CompiledModel {
  ModelIdentity identity{};
  LinearWeatherCore tables{};
  NoveltyView novelty{};
};

/// The ModelImage of a compiled model: every table as the model file holds it (features
/// the packed novelty tables leave out get zero means and whitening rows).
void expand_model(const CompiledModel& compiled, ModelImage* out);

/// A CompiledModel of a ModelImage's tables (copied) and a view of its novelty tables: the
/// image must outlive it. For a model read into RAM where a CompiledModel is expected (the
/// C task API's model handle).
CompiledModel compiled_view(const ModelImage& image);

/// 1: 16 features (652 bytes); 2: kFeatureCount features; 3: + the interval and novelty blocks.
inline constexpr std::uint16_t kModelFormatVersion = 3;
/// Header 12 + ROI 28 + scaling 16 per feature + 5 heads of (features + 1) int32 +
/// calibration 12 bytes: 1296 bytes for 34 features.
inline constexpr std::size_t kModelCoreSize = 72 + 36 * kFeatureCount;
/// RegressionIntervals: four int32, right after the rain-rate head (at kModelCoreSize).
inline constexpr std::size_t kModelIntervalBlockSize = 16;
/// Threshold 4 + z range 8 per feature + per class mean 4 per feature and the whitening
/// triangle 4 per entry: 7824 bytes for 34 features. Right after the interval block.
inline constexpr std::size_t kNoveltyBlockSize =
    4 + 8 * kFeatureCount + kNoveltyClassCount * 4 * (kFeatureCount + kNoveltyTriangle);
inline constexpr std::size_t kModelNoveltyOffset = kModelCoreSize + kModelIntervalBlockSize;
inline constexpr std::size_t kModelCrcSize = 4;
inline constexpr std::size_t kModelFileSize =
    kModelCoreSize + kModelIntervalBlockSize + kNoveltyBlockSize + kModelCrcSize;

enum class [[nodiscard]] ModelCheck : std::uint8_t{
    ok = 0,
    too_short,            ///< fewer bytes than the header or the format needs
    too_long,             ///< bytes after the CRC
    bad_magic,            ///< not "LWXM"
    unsupported_version,  ///< format version other than kModelFormatVersion
    bad_crc,              ///< corrupted
    out_of_range,         ///< CRC good but a table field outside its documented range
    sensor_mismatch,
    return_mode_mismatch,
    roi_mismatch,
    feature_version_mismatch,  ///< trained on other feature definitions
    counting_mismatch,         ///< other DualCounting
};
const char* to_string(ModelCheck check);

/// Writes kModelFileSize bytes. buffer_full when capacity is smaller, invalid_argument for a
/// null pointer or tables_in_range() false. *written (may be null) is 0 on failure.
Status serialize_model(const LinearWeatherModel& model, const ModelIdentity& identity,
                       std::uint8_t* out, std::size_t capacity, std::size_t* written);

/// Sensor, return mode, ROI, counting and feature version all equal.
bool same_identity(const ModelIdentity& a, const ModelIdentity& b);

/// The identity a model file was trained for, after the size, magic, version and CRC checks
/// of parse_model() (the tables are not checked). *out (may be null) is written only when
/// the result is ok. For tools that read a file before they know what it is for.
ModelCheck read_model_identity(const std::uint8_t* data, std::size_t size, ModelIdentity* out);

/// Checks, in this order: size, magic, version, exact size, CRC, ranges, then the identity
/// against `expected` (sensor, return mode, ROI, feature version, counting). *out is
/// written only when the result is ok.
ModelCheck parse_model(const std::uint8_t* data, std::size_t size, const ModelIdentity& expected,
                       LinearWeatherModel* out);

}  // namespace lidarwx
