// Fixed-point linear weather model. Formats and overflow bounds: weather_model.hpp.
#include "lidarwx/weather_model.hpp"

#include "lidarwx/crc32.hpp"
#include "lidarwx/fixed_point.hpp"

namespace lidarwx {
namespace {

// ---- arithmetic helpers --------------------------------------------------------------------

/// 2^e exactly, |e| <= 62 (bounded loop, no libm).
double pow2(int e) {
  double p = 1.0;
  const double step = e >= 0 ? 2.0 : 0.5;
  const int n = e >= 0 ? e : -e;
  for (int i = 0; i < n && i < 62; ++i) {
    p *= step;
  }
  return p;
}

// 2^(-i/256), i = 0..256, in Q2.30: computed at compile time from exp's Taylor series.
constexpr double exp_taylor(double x) {
  double term = 1.0;
  double sum = 1.0;
  for (int k = 1; k < 40; ++k) {
    term *= x / k;
    sum += term;
  }
  return sum;
}

constexpr std::array<std::uint32_t, 257> make_exp2_table() {
  constexpr double kLn2 = 0.693147180559945309417232121458176568;
  std::array<std::uint32_t, 257> t{};
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double v = exp_taylor(-static_cast<double>(i) * kLn2 / 256.0) * 1073741824.0;
    // v lies in [2^29, 2^30], where v + 0.5 is exact: the cast rounds correctly.
    t[i] = static_cast<std::uint32_t>(v + 0.5);  // NOLINT(bugprone-incorrect-roundings)
  }
  return t;
}

constexpr std::array<std::uint32_t, 257> kExp2Table = make_exp2_table();
static_assert(kExp2Table[0] == (1U << 30), "2^0");
static_assert(kExp2Table[256] == (1U << 29), "2^-1");

// |w z| <= 2^31 * 2^23 per term and the bias <= 2^47: the accumulator stays below 2^63.
static_assert(kFeatureCount * (std::uint64_t{1} << 54) + (std::uint64_t{1} << 47) <
                  (std::uint64_t{1} << 63),
              "linear head accumulator may overflow");

std::int64_t evaluate(const LinearHead& head, const std::array<std::int32_t, kFeatureCount>& z) {
  std::int64_t acc = static_cast<std::int64_t>(head.bias_q16) * (std::int64_t{1} << kZFracBits);
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    acc += static_cast<std::int64_t>(head.weight_q16[f]) * z[f];
  }
  return acc;
}

/// log2(MOR / 1 m) in Q16 -> metres: clamped to [0, 20], then 2^y.
std::int32_t mor_from_log2_q16(std::int32_t y) {
  y = y < 0 ? 0 : (y > kMaxLog2MorQ16 ? kMaxLog2MorQ16 : y);
  // 2^y = 2^(y - 21) * 2^21; 2^(y - 21) <= 2^-1 in Q2.30, so >> 9 gives metres.
  const std::uint32_t v = exp2_neg_q30(static_cast<std::uint32_t>((21 << 16) - y));
  return static_cast<std::int32_t>((v >> 9) + ((v >> 8) & 1U));
}

/// Rain-rate head output in Q32.32 -> Q8.8 mm/h clamped to [0, 65535].
std::uint16_t rain_q8_from_q32(std::int64_t y_q32) {
  const std::int64_t y = round_shift(y_q32, kScoreFracBits - 8);
  return static_cast<std::uint16_t>(y < 0 ? 0 : (y > 65535 ? 65535 : y));
}

// ---- little-endian byte stream ---------------------------------------------------------

struct Writer {
  std::uint8_t* p;
  std::size_t at = 0;
  void u8(std::uint8_t v) { p[at++] = v; }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v & 0xFFU));
    u8(static_cast<std::uint8_t>(v >> 8));
  }
  void u32(std::uint32_t v) {
    for (unsigned k = 0; k < 4U; ++k) {
      u8(static_cast<std::uint8_t>((v >> (8U * k)) & 0xFFU));
    }
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void head(const LinearHead& h) {
    for (const std::int32_t w : h.weight_q16) {
      i32(w);
    }
    i32(h.bias_q16);
  }
};

struct Reader {
  const std::uint8_t* p;
  std::size_t at = 0;
  std::uint8_t u8() { return p[at++]; }
  std::uint16_t u16() {
    const std::uint16_t lo = u8();
    return static_cast<std::uint16_t>(lo | (u8() << 8));
  }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (unsigned k = 0; k < 4U; ++k) {
      v |= static_cast<std::uint32_t>(u8()) << (8U * k);
    }
    return v;
  }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  void head(LinearHead* h) {
    for (std::int32_t& w : h->weight_q16) {
      w = i32();
    }
    h->bias_q16 = i32();
  }
};

constexpr std::uint8_t kMagic[4] = {'L', 'W', 'X', 'M'};
constexpr std::size_t kHeaderSize = 6;  // magic + format version

void write_novelty(Writer& w, const NoveltyModel& n) {
  w.i32(n.distance_threshold_q16);
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    w.i32(n.z_min_q16[f]);
    w.i32(n.z_max_q16[f]);
  }
  for (const NoveltyGaussian& g : n.classes) {
    for (const std::int32_t m : g.mean_q16) {
      w.i32(m);
    }
    for (const std::int32_t v : g.whiten_q16) {
      w.i32(v);
    }
  }
}

void read_novelty(Reader& r, NoveltyModel& n) {
  n.distance_threshold_q16 = r.i32();
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    n.z_min_q16[f] = r.i32();
    n.z_max_q16[f] = r.i32();
  }
  for (NoveltyGaussian& g : n.classes) {
    for (std::int32_t& m : g.mean_q16) {
      m = r.i32();
    }
    for (std::int32_t& v : g.whiten_q16) {
      v = r.i32();
    }
  }
}

void write_roi(Writer& w, const RoiBox& r) {
  w.i32(r.x_min_mm);
  w.i32(r.x_max_mm);
  w.i32(r.y_min_mm);
  w.i32(r.y_max_mm);
  w.i32(r.z_min_mm);
  w.i32(r.z_max_mm);
  w.u32(r.min_range_mm);
}

RoiBox read_roi(Reader& r) {
  RoiBox b;
  b.x_min_mm = r.i32();
  b.x_max_mm = r.i32();
  b.y_min_mm = r.i32();
  b.y_max_mm = r.i32();
  b.z_min_mm = r.i32();
  b.z_max_mm = r.i32();
  b.min_range_mm = r.u32();
  return b;
}

}  // namespace

const char* to_string(WeatherClass cls) {
  switch (cls) {
    case WeatherClass::clear: return "clear";
    case WeatherClass::rain: return "rain";
    case WeatherClass::fog: return "fog";
    case WeatherClass::not_assessable: return "not_assessable";
  }
  return "unknown";
}

const char* to_string(ModelCheck check) {
  switch (check) {
    case ModelCheck::ok: return "ok";
    case ModelCheck::too_short: return "model too short (truncated)";
    case ModelCheck::too_long: return "model too long (bytes after the CRC)";
    case ModelCheck::bad_magic: return "not a lidarwx model (bad magic)";
    case ModelCheck::unsupported_version: return "unsupported model format version";
    case ModelCheck::bad_crc: return "model corrupted (CRC mismatch)";
    case ModelCheck::out_of_range: return "model table field out of range";
    case ModelCheck::sensor_mismatch: return "model trained for another sensor";
    case ModelCheck::return_mode_mismatch: return "model trained for another return mode";
    case ModelCheck::roi_mismatch: return "model trained for another ROI";
    case ModelCheck::feature_version_mismatch: return "model trained on other feature definitions";
    case ModelCheck::counting_mismatch: return "model trained with other dual-return counting";
  }
  return "unknown model check";
}

namespace {

void quantize_scaled(const FeatureVector& features,
                     const std::array<FeatureScaling, kFeatureCount>& scaling,
                     QuantizedFeatures& out, std::uint32_t* clipped);
std::array<std::uint16_t, kClassCount> probabilities(
    const std::array<std::int64_t, kClassCount>& score,
    const std::array<std::int32_t, kClassCount>& calibration_q16);

}  // namespace

bool tables_in_range(const LinearWeatherModel& model) {
  return tables_in_range(model, novelty_view(model.novelty));
}

bool tables_in_range(const LinearWeatherCore& model, const NoveltyView& novelty) {
  for (const FeatureScaling& s : model.scaling) {
    if (s.exponent < kMinFeatureExponent || s.exponent > kMaxFeatureExponent ||
        s.shift > kMaxScaleShift) {
      return false;
    }
  }
  if ((model.regression_heads & ~(kHeadLog2Mor | kHeadRainRate | kHeadIntervals)) != 0 ||
      !novelty_in_range(novelty)) {
    return false;
  }
  const RegressionIntervals& i = model.intervals;
  if ((model.regression_heads & kHeadIntervals) == 0U) {  // no block: all offsets zero
    return i.log2_mor_low_q16 == 0 && i.log2_mor_high_q16 == 0 && i.rain_low_q16 == 0 &&
           i.rain_high_q16 == 0;
  }
  return (model.regression_heads & (kHeadLog2Mor | kHeadRainRate)) ==
             (kHeadLog2Mor | kHeadRainRate) &&
         i.log2_mor_low_q16 <= 0 && i.log2_mor_high_q16 >= 0 && i.rain_low_q16 <= 0 &&
         i.rain_high_q16 >= 0 && i.log2_mor_high_q16 <= kMaxLog2MorQ16 &&
         i.log2_mor_low_q16 >= -kMaxLog2MorQ16;
}

std::int32_t quantize_weight(double value, int frac_bits, std::uint32_t* clipped) {
  const int e = frac_bits < -62 ? -62 : (frac_bits > 62 ? 62 : frac_bits);
  const double v = value * pow2(e);
  if (!(v == v)) {  // NaN
    if (clipped != nullptr) count_up(*clipped);
    return 0;
  }
  if (v >= 2147483647.5) {
    if (clipped != nullptr) count_up(*clipped);
    return INT32_MAX;
  }
  if (v <= -2147483648.5) {
    if (clipped != nullptr) count_up(*clipped);
    return INT32_MIN;
  }
  // Round half away from zero. The truncating cast is a floor for the magnitude, and the
  // fraction is an exact difference: adding 0.5 first would round 0.49999999999999994 up.
  const double magnitude = v < 0.0 ? -v : v;
  const std::int64_t whole = static_cast<std::int64_t>(magnitude);
  const std::int64_t r = whole + (magnitude - static_cast<double>(whole) >= 0.5 ? 1 : 0);
  return saturate<std::int32_t>(v < 0.0 ? -r : r);
}

void quantize_features(const FeatureVector& features, const LinearWeatherCore& model,
                       QuantizedFeatures& out, std::uint32_t* clipped) {
  quantize_scaled(features, model.scaling, out, clipped);
}

namespace {
void quantize_scaled(const FeatureVector& features,
                     const std::array<FeatureScaling, kFeatureCount>& scaling,
                     QuantizedFeatures& out, std::uint32_t* clipped) {
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    const FeatureScaling& s = scaling[f];
    out.x_q[f] = features.valid(static_cast<Feature>(f))
                     ? quantize_weight(features.value[f], s.exponent, clipped)
                     : s.fill_q;
  }
}
}  // namespace

std::int32_t standardize(std::int32_t x_q, const FeatureScaling& scaling, std::uint8_t* saturated) {
  const std::int64_t d = static_cast<std::int64_t>(x_q) - scaling.mean_q;  // |d| < 2^32
  const unsigned shift = scaling.shift > kMaxScaleShift ? 62U : scaling.shift;
  const std::int64_t z = round_shift(d * scaling.scale_q, shift);  // |d * s| < 2^63
  if (z > kZLimitQ16 || z < -kZLimitQ16) {
    if (saturated != nullptr) {
      count_up(*saturated);
    }
    return z > 0 ? kZLimitQ16 : -kZLimitQ16;
  }
  return static_cast<std::int32_t>(z);
}

std::uint32_t exp2_neg_q30(std::uint32_t u_q16) {
  const std::uint32_t k = u_q16 >> 16;
  if (k >= 31U) {
    return 0;
  }
  const std::uint32_t frac = u_q16 & 0xFFFFU;
  const std::uint32_t i = frac >> 8;
  const std::uint32_t rem = frac & 0xFFU;
  const std::uint32_t hi = kExp2Table[i];
  const std::uint32_t lo = kExp2Table[i + 1U];
  // (hi - lo) < 2^22
  const std::int64_t t = std::int64_t{hi} - round_shift(std::int64_t{hi - lo} * rem, 8);
  return static_cast<std::uint32_t>(round_shift(t, k));
}

std::array<std::uint16_t, kClassCount> calibrated_probabilities(
    const std::array<std::int64_t, kClassCount>& score, const LinearWeatherCore& model) {
  return probabilities(score, model.calibration_q16);
}

namespace {
std::array<std::uint16_t, kClassCount> probabilities(
    const std::array<std::int64_t, kClassCount>& score,
    const std::array<std::int32_t, kClassCount>& calibration_q16) {
  std::array<std::int32_t, kClassCount> l{};
  std::int32_t l_max = INT32_MIN;
  for (std::size_t c = 0; c < kClassCount; ++c) {
    const std::int64_t margin_q16 =
        saturate<std::int32_t>(round_shift(score[c], kScoreFracBits - 16));
    l[c] = saturate<std::int32_t>(round_shift(margin_q16 * calibration_q16[c], 16));  // < 2^62
    l_max = l[c] > l_max ? l[c] : l_max;
  }
  std::array<std::uint64_t, kClassCount> e{};
  std::uint64_t sum = 0;
  for (std::size_t c = 0; c < kClassCount; ++c) {
    const std::int64_t u = static_cast<std::int64_t>(l_max) - l[c];  // 0 .. 2^32 - 1
    e[c] = u >= (std::int64_t{31} << 16) ? 0U : exp2_neg_q30(static_cast<std::uint32_t>(u));
    sum += e[c];  // the maximum contributes 2^30, so sum >= 2^30
  }
  std::array<std::uint16_t, kClassCount> p{};
  for (std::size_t c = 0; c < kClassCount; ++c) {
    const std::uint64_t q = ((e[c] << 16) + sum / 2U) / sum;
    p[c] = static_cast<std::uint16_t>(q > 65535U ? 65535U : q);
  }
  return p;
}
}  // namespace

WeatherDecision classify(const QuantizedFeatures& features, const LinearWeatherModel& model) {
  return classify(features, model, novelty_view(model.novelty));
}

WeatherDecision classify(const QuantizedFeatures& features, const LinearWeatherCore& model,
                         const NoveltyView& novelty) {
  WeatherDecision d;
  std::array<std::int32_t, kFeatureCount> z{};
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    z[f] = standardize(features.x_q[f], model.scaling[f], &d.saturated_features);
  }
  std::size_t best = 0;
  for (std::size_t c = 0; c < kClassCount; ++c) {
    d.score[c] = evaluate(model.classes[c], z);
    if (d.score[c] > d.score[best]) {
      best = c;
    }
  }
  d.probability_q16 = probabilities(d.score, model.calibration_q16);
  // The paper's rule, the argmax. Whether a weak frame may raise an alarm is the status
  // layer's policy (HysteresisConfig::min_confidence_q16), not the classifier's.
  d.cls = static_cast<WeatherClass>(best);
  d.confidence_q16 = d.probability_q16[best];
  d.novelty = assess_novelty(z, novelty);
  if (!d.novelty.assessable) {
    d.confidence_q16 = 0;  // unlike the training data: no confident class, no quantities
    return d;
  }

  const bool intervals = (model.regression_heads & kHeadIntervals) != 0U;
  if (d.cls == WeatherClass::fog && (model.regression_heads & kHeadLog2Mor) != 0U) {
    const std::int32_t y =
        saturate<std::int32_t>(round_shift(evaluate(model.log2_mor, z), kScoreFracBits - 16));
    d.mor_m = mor_from_log2_q16(y);
    if (intervals) {
      d.mor_low_m = mor_from_log2_q16(
          saturate<std::int32_t>(std::int64_t{y} + model.intervals.log2_mor_low_q16));
      d.mor_high_m = mor_from_log2_q16(
          saturate<std::int32_t>(std::int64_t{y} + model.intervals.log2_mor_high_q16));
    }
  }
  if (d.cls == WeatherClass::rain && (model.regression_heads & kHeadRainRate) != 0U) {
    const std::int64_t y_q32 = evaluate(model.rain_rate, z);
    d.rain_rate_q8 = rain_q8_from_q32(y_q32);
    if (intervals) {  // offsets Q15.16 -> Q32.32; |acc| < 2^60, |offset << 16| < 2^47
      d.rain_low_q8 = rain_q8_from_q32(y_q32 + std::int64_t{model.intervals.rain_low_q16} * 65536);
      d.rain_high_q8 =
          rain_q8_from_q32(y_q32 + std::int64_t{model.intervals.rain_high_q16} * 65536);
    }
  }
  return d;
}

// ---- model file ---------------------------------------------------------------------------

Status serialize_model(const LinearWeatherModel& model, const ModelIdentity& identity,
                       std::uint8_t* out, std::size_t capacity, std::size_t* written) {
  if (written != nullptr) {
    *written = 0;
  }
  if (out == nullptr || !tables_in_range(model)) {
    return Status::invalid_argument;
  }
  if (capacity < kModelFileSize) {
    return Status::buffer_full;
  }
  Writer w{out};
  for (const std::uint8_t m : kMagic) {
    w.u8(m);
  }
  w.u16(kModelFormatVersion);
  w.u16(identity.feature_version);
  w.u8(static_cast<std::uint8_t>(identity.sensor));
  w.u8(static_cast<std::uint8_t>(identity.return_mode));
  w.u8(static_cast<std::uint8_t>(identity.dual_counting));
  w.u8(model.regression_heads);
  write_roi(w, identity.roi);
  for (const FeatureScaling& s : model.scaling) {
    w.u8(static_cast<std::uint8_t>(s.exponent));
    w.u8(s.shift);
    w.u16(0);  // reserved
    w.i32(s.mean_q);
    w.i32(s.scale_q);
    w.i32(s.fill_q);
  }
  for (const LinearHead& h : model.classes) {
    w.head(h);
  }
  for (const std::int32_t c : model.calibration_q16) {
    w.i32(c);
  }
  w.head(model.log2_mor);
  w.head(model.rain_rate);
  static_assert(kModelCoreSize == 72 + 36 * kFeatureCount, "core layout of docs/model-format.md");
  // Interval block (format 3), self-contained: kModelIntervalBlockSize bytes at kModelCoreSize.
  w.i32(model.intervals.log2_mor_low_q16);
  w.i32(model.intervals.log2_mor_high_q16);
  w.i32(model.intervals.rain_low_q16);
  w.i32(model.intervals.rain_high_q16);
  write_novelty(w, model.novelty);  // at kModelNoveltyOffset
  w.u32(crc32(out, w.at));
  if (written != nullptr) {
    *written = w.at;
  }
  return Status::ok;
}

namespace {

/// Size, magic, version and CRC: the checks that come before any field is trusted.
ModelCheck check_envelope(const std::uint8_t* data, std::size_t size) {
  if (data == nullptr || size < kHeaderSize) {
    return ModelCheck::too_short;
  }
  Reader r{data};
  for (const std::uint8_t m : kMagic) {
    if (r.u8() != m) {
      return ModelCheck::bad_magic;
    }
  }
  if (r.u16() != kModelFormatVersion) {
    return ModelCheck::unsupported_version;
  }
  if (size < kModelFileSize) {
    return ModelCheck::too_short;
  }
  if (size > kModelFileSize) {
    return ModelCheck::too_long;
  }
  Reader crc_reader{data, kModelFileSize - kModelCrcSize};
  if (crc_reader.u32() != crc32(data, kModelFileSize - kModelCrcSize)) {
    return ModelCheck::bad_crc;
  }
  return ModelCheck::ok;
}

}  // namespace

bool same_identity(const ModelIdentity& a, const ModelIdentity& b) {
  return a.sensor == b.sensor && a.return_mode == b.return_mode && same_roi(a.roi, b.roi) &&
         a.dual_counting == b.dual_counting && a.feature_version == b.feature_version;
}

ModelCheck read_model_identity(const std::uint8_t* data, std::size_t size, ModelIdentity* out) {
  const ModelCheck envelope = check_envelope(data, size);
  if (envelope != ModelCheck::ok || out == nullptr) {
    return envelope;
  }
  Reader r{data, sizeof kMagic + 2U};  // after magic and format version
  out->feature_version = r.u16();
  out->sensor = static_cast<SensorModel>(r.u8());
  out->return_mode = static_cast<vlp16::ReturnMode>(r.u8());
  out->dual_counting = static_cast<DualCounting>(r.u8());
  (void)r.u8();  // regression heads
  out->roi = read_roi(r);
  return ModelCheck::ok;
}

ModelCheck parse_model(const std::uint8_t* data, std::size_t size, const ModelIdentity& expected,
                       LinearWeatherModel* out) {
  const ModelCheck envelope = check_envelope(data, size);
  if (envelope != ModelCheck::ok) {
    return envelope;
  }
  Reader r{data, sizeof kMagic + 2U};  // after magic and format version

  ModelIdentity id;
  id.feature_version = r.u16();
  const std::uint8_t sensor = r.u8();
  const std::uint8_t mode = r.u8();
  const std::uint8_t counting = r.u8();
  LinearWeatherModel m;
  m.regression_heads = r.u8();
  id.roi = read_roi(r);
  bool reserved_zero = true;
  for (FeatureScaling& s : m.scaling) {
    s.exponent = static_cast<std::int8_t>(r.u8());
    s.shift = r.u8();
    reserved_zero = reserved_zero && r.u16() == 0U;
    s.mean_q = r.i32();
    s.scale_q = r.i32();
    s.fill_q = r.i32();
  }
  for (LinearHead& h : m.classes) {
    r.head(&h);
  }
  for (std::int32_t& c : m.calibration_q16) {
    c = r.i32();
  }
  r.head(&m.log2_mor);
  r.head(&m.rain_rate);
  m.intervals.log2_mor_low_q16 = r.i32();
  m.intervals.log2_mor_high_q16 = r.i32();
  m.intervals.rain_low_q16 = r.i32();
  m.intervals.rain_high_q16 = r.i32();
  read_novelty(r, m.novelty);

  if (!reserved_zero || !tables_in_range(m)) {
    return ModelCheck::out_of_range;
  }
  // Compare raw bytes: an unknown enum value is a mismatch, never a cast to an invalid enum.
  if (sensor != static_cast<std::uint8_t>(expected.sensor)) {
    return ModelCheck::sensor_mismatch;
  }
  if (mode != static_cast<std::uint8_t>(expected.return_mode)) {
    return ModelCheck::return_mode_mismatch;
  }
  if (!same_roi(id.roi, expected.roi)) {
    return ModelCheck::roi_mismatch;
  }
  if (id.feature_version != expected.feature_version) {
    return ModelCheck::feature_version_mismatch;
  }
  if (counting != static_cast<std::uint8_t>(expected.dual_counting)) {
    return ModelCheck::counting_mismatch;
  }
  if (out != nullptr) {
    *out = m;
  }
  return ModelCheck::ok;
}

void expand_model(const CompiledModel& compiled, ModelImage* out) {
  if (out == nullptr) {
    return;
  }
  out->identity = compiled.identity;
  const LinearWeatherCore& core = compiled.tables;
  LinearWeatherModel& m = out->tables;
  m.scaling = core.scaling;
  m.classes = core.classes;
  m.calibration_q16 = core.calibration_q16;
  m.regression_heads = core.regression_heads;
  m.log2_mor = core.log2_mor;
  m.rain_rate = core.rain_rate;
  m.intervals = core.intervals;
  NoveltyModel& n = out->tables.novelty;
  n = NoveltyModel{};
  const NoveltyView& v = compiled.novelty;
  n.distance_threshold_q16 = v.distance_threshold_q16;
  if (v.z_min_q16 != nullptr && v.z_max_q16 != nullptr) {
    n.z_min_q16 = *v.z_min_q16;
    n.z_max_q16 = *v.z_max_q16;
  }
  const std::size_t count = v.feature_count <= kFeatureCount ? v.feature_count : 0U;
  for (std::size_t c = 0; c < kNoveltyClassCount; ++c) {
    if (count == 0U || v.features == nullptr || v.mean_q16[c] == nullptr ||
        v.whiten_q16[c] == nullptr) {
      continue;
    }
    NoveltyGaussian& g = n.classes[c];
    for (std::size_t p = 0; p < count; ++p) {
      const std::size_t f = v.features[p];
      if (f >= kFeatureCount) {
        continue;  // not a feature (novelty_in_range rejects such a view)
      }
      g.mean_q16[f] = v.mean_q16[c][p];
      for (std::size_t q = 0; q <= p; ++q) {
        const std::size_t k = v.features[q];
        if (k <= f) {  // ascending in a valid view
          g.whiten_q16[novelty_triangle_index(f, k)] =
              v.whiten_q16[c][novelty_triangle_index(p, q)];
        }
      }
    }
  }
}

CompiledModel compiled_view(const ModelImage& image) {
  CompiledModel c;
  c.identity = image.identity;
  const LinearWeatherModel& m = image.tables;
  c.tables.scaling = m.scaling;
  c.tables.classes = m.classes;
  c.tables.calibration_q16 = m.calibration_q16;
  c.tables.regression_heads = m.regression_heads;
  c.tables.log2_mor = m.log2_mor;
  c.tables.rain_rate = m.rain_rate;
  c.tables.intervals = m.intervals;
  c.novelty = novelty_view(m.novelty);
  return c;
}

}  // namespace lidarwx
