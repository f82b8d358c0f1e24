// CRC-32, the fixed-point linear weather model against a double-precision reference, and
// the model file format (round trip and every refusal).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <type_traits>
#include <vector>

#include "lidarwx/crc32.hpp"
#include "lidarwx/weather_model.hpp"

namespace lidarwx {
namespace {

// ---- CRC-32 -------------------------------------------------------------------------------

TEST(Crc32, StandardVectors) {
  const char* check = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(check), 9), 0xCBF43926U);
  EXPECT_EQ(crc32(nullptr, 0), 0x00000000U);
  const std::uint8_t a = 'a';
  EXPECT_EQ(crc32(&a, 1), 0xE8B7BE43U);
  const char* fox = "The quick brown fox jumps over the lazy dog";
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(fox), std::strlen(fox)), 0x414FA339U);
  const std::array<std::uint8_t, 32> zeros{};
  EXPECT_EQ(crc32(zeros.data(), zeros.size()), 0x190A55ADU);
}

TEST(Crc32, IncrementalEqualsOneShot) {
  std::array<std::uint8_t, 1000> data{};
  std::mt19937 rng(7);
  for (auto& b : data) b = static_cast<std::uint8_t>(rng());
  const std::uint32_t whole = crc32(data.data(), data.size());
  for (std::size_t cut : {std::size_t{0}, std::size_t{1}, std::size_t{333}, std::size_t{1000}}) {
    Crc32 c;
    c.update(data.data(), cut);
    c.update(data.data() + cut, data.size() - cut);
    EXPECT_EQ(c.value(), whole) << cut;
  }
  Crc32 c;
  c.update(data.data(), 10);
  c.reset();
  EXPECT_EQ(c.value(), 0U);
}

// ---- a hand-made model, kept in double and quantised -----------------------------------

struct Range {
  double lo, hi;
};
// Plausible training ranges of the features (docs/features.md units); the square roots of
// isolated-return counts reach about 60.
constexpr std::array<Range, kFeatureCount> kRanges = {{
    {0, 20000}, {0, 20000}, {0, 10}, {0, 20}, {0, 20}, {0, 20}, {1, 2}, {0, 0.25},
    {0, 20}, {-90, 90}, {-15, 15}, {0, 10000}, {0, 255}, {0, 100}, {0, 100}, {0, 100},
    {0, 60}, {0, 60}, {0, 60}, {0, 60}, {0, 60}, {0, 60}, {0, 60}, {0, 60}, {0, 60},
    {0, 60}, {0, 60}, {0, 60}, {0, 60}, {0, 60}, {0, 60}, {0, 60}, {0, 60}, {0, 60},
    // version 4: isolated counts over all intensities, empty shares, range percentiles
    // (m), far shares, relative intensity
    {0, 100}, {0, 100}, {0, 100}, {0, 100}, {0, 100}, {0, 100}, {0, 1}, {0, 1}, {0, 1},
    {0, 1}, {0, 130}, {0, 130}, {0, 1}, {0, 1}, {0, 50}}};
static_assert(kFeatureCount == 49, "one range per feature");

struct DoubleModel {
  std::array<double, kFeatureCount> mu{}, s{};
  std::array<std::array<double, kFeatureCount>, kClassCount> w{};
  std::array<double, kClassCount> b{};
  std::array<double, kClassCount> temperature{};
};

/// Largest exponent with max|x| * 2^e < 2^30 (2x headroom below int32).
int choose_exponent(double max_abs) {
  int e = kMaxFeatureExponent;
  while (e > kMinFeatureExponent && max_abs * std::ldexp(1.0, e) >= std::ldexp(1.0, 30)) --e;
  return e;
}

LinearWeatherModel quantize(const DoubleModel& d) {
  LinearWeatherModel m{};
  std::uint32_t clipped = 0;
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    FeatureScaling& sc = m.scaling[f];
    const int e = choose_exponent(std::max(std::fabs(kRanges[f].lo), std::fabs(kRanges[f].hi)));
    int shift = 0;
    while (shift < kMaxScaleShift && d.s[f] * std::ldexp(1.0, 16 - e + shift) < std::ldexp(1.0, 29)) {
      ++shift;
    }
    sc.exponent = static_cast<std::int8_t>(e);
    sc.shift = static_cast<std::uint8_t>(shift);
    sc.mean_q = quantize_weight(d.mu[f], e, &clipped);
    sc.scale_q = quantize_weight(d.s[f], 16 - e + shift, &clipped);
    sc.fill_q = sc.mean_q;
  }
  for (std::size_t c = 0; c < kClassCount; ++c) {
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      m.classes[c].weight_q16[f] = quantize_weight(d.w[c][f], kWeightFracBits, &clipped);
    }
    m.classes[c].bias_q16 = quantize_weight(d.b[c], kWeightFracBits, &clipped);
    m.calibration_q16[c] = quantize_weight(1.0 / std::log(2.0) / d.temperature[c], 16, &clipped);
  }
  EXPECT_EQ(clipped, 0U);
  return m;
}

DoubleModel make_double_model(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> weight(-2.0, 2.0);
  DoubleModel d;
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    d.mu[f] = kRanges[f].lo + (kRanges[f].hi - kRanges[f].lo) * 0.4;
    d.s[f] = std::sqrt(12.0) / (kRanges[f].hi - kRanges[f].lo);  // 1 / sigma of uniform
  }
  for (std::size_t c = 0; c < kClassCount; ++c) {
    for (std::size_t f = 0; f < kFeatureCount; ++f) d.w[c][f] = weight(rng);
    d.b[c] = weight(rng) * 0.5;
  }
  d.temperature = {0.5, 1.0, 2.0};
  return d;
}

FeatureVector random_features(std::mt19937& rng, double invalid_probability) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  FeatureVector v;
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    if (unit(rng) < invalid_probability) continue;
    v.value[f] = kRanges[f].lo + (kRanges[f].hi - kRanges[f].lo) * unit(rng);
    v.valid_mask |= std::uint64_t{1} << f;  // all 34 bits (1U << f is UB from f = 32)
  }
  return v;
}

struct Reference {
  std::array<double, kClassCount> score{};
  double bound = 0.0;  ///< proven bound on |fixed - double| of every score
};

/// The same model in double from the un-quantised parameters, and the error bound of the
/// fixed-point evaluation for this input (quantisation of x, mu, s, z, w, b: header formats).
Reference reference(const DoubleModel& d, const LinearWeatherModel& m, const FeatureVector& v) {
  Reference r;
  std::array<double, kFeatureCount> z{}, dz{};
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    if (!v.valid(static_cast<Feature>(f))) continue;  // fill = mean: z = 0 exactly in both
    const int e = m.scaling[f].exponent;
    const int shift = m.scaling[f].shift;
    z[f] = (v.value[f] - d.mu[f]) * d.s[f];
    dz[f] = d.s[f] * std::ldexp(1.0, -e)                                        // x_q, mean_q
            + (std::fabs(v.value[f] - d.mu[f]) + std::ldexp(1.0, -e)) *
                  std::ldexp(0.5, e - 16 - shift)                                // scale_q
            + std::ldexp(0.5, -16) + 1e-12;                                      // z rounding
  }
  double worst = 0.0;
  for (std::size_t c = 0; c < kClassCount; ++c) {
    double s = d.b[c];
    double bound = std::ldexp(0.5, -16);  // bias
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      s += d.w[c][f] * z[f];
      bound += (std::fabs(d.w[c][f]) + std::ldexp(0.5, -16)) * dz[f] +
               std::ldexp(0.5, -16) * std::fabs(z[f]);
    }
    r.score[c] = s;
    worst = std::max(worst, bound);
  }
  r.bound = worst;
  return r;
}

std::size_t argmax(const std::array<double, kClassCount>& s) {
  std::size_t best = 0;
  for (std::size_t c = 1; c < kClassCount; ++c) {
    if (s[c] > s[best]) best = c;
  }
  return best;
}

double to_double(std::int64_t score_q32) { return std::ldexp(static_cast<double>(score_q32), -32); }

TEST(WeatherModel, IsALiteralTypeForFlash) {
  static_assert(std::is_trivially_copyable<LinearWeatherModel>::value, "flash table");
  constexpr LinearWeatherModel kModel = {{{}, {}, {{94548, 94548, 94548}}, kHeadLog2Mor, {}, {}}};
  static_assert(kModel.calibration_q16[2] == 94548, "constexpr aggregate");
  constexpr LinearWeatherModel kBuilt = [] {
    LinearWeatherModel m{};
    m.classes[1].bias_q16 = 1 << 16;
    return m;
  }();
  QuantizedFeatures q;
  EXPECT_EQ(classify(q, kBuilt).cls, WeatherClass::rain);
  EXPECT_EQ(classify(q, kModel).mor_m, 0);  // clear: no MOR
}

// Scores (0, b, 0) at temperature 1: p_rain = e^b / (e^b + 2), below one half when
// b < ln 2. The decision is the argmax even then: a weak frame keeps its class and its
// confidence, and the status layer decides what it may do.
TEST(WeatherModel, TheDecisionIsTheArgmaxWithItsProbability) {
  for (const double b : {-0.3, 0.3, 0.6, 0.68, 0.71, 0.8, 2.0}) {
    LinearWeatherModel m{};
    for (std::size_t c = 0; c < kClassCount; ++c) {
      m.calibration_q16[c] = quantize_weight(1.4426950408889634, 16, nullptr);  // log2(e)
    }
    m.classes[1].bias_q16 = quantize_weight(b, kWeightFracBits, nullptr);
    QuantizedFeatures q;
    const WeatherDecision d = classify(q, m);
    EXPECT_EQ(d.cls, b > 0.0 ? WeatherClass::rain : WeatherClass::clear) << b;
    EXPECT_EQ(d.confidence_q16, d.probability_q16[static_cast<std::size_t>(d.cls)]) << b;
    EXPECT_NEAR(d.probability_q16[1] / 65536.0, std::exp(b) / (std::exp(b) + 2.0), 1e-4) << b;
  }
}

TEST(WeatherModel, QuantizerRoundsAndSaturatesWithCounts) {
  std::uint32_t clipped = 0;
  EXPECT_EQ(quantize_weight(0.25, 16, &clipped), 16384);
  EXPECT_EQ(quantize_weight(1.5, 0, &clipped), 2);
  EXPECT_EQ(quantize_weight(-1.5, 0, &clipped), -2);
  EXPECT_EQ(quantize_weight(-0.49, 0, &clipped), 0);
  // The largest double below one half: adding 0.5 before truncating rounds it up to 1.
  EXPECT_EQ(quantize_weight(0.49999999999999994, 0, &clipped), 0);
  EXPECT_EQ(quantize_weight(-0.49999999999999994, 0, &clipped), 0);
  EXPECT_EQ(quantize_weight(3.0, -1, &clipped), 2);  // 1.5 rounds away from zero
  EXPECT_EQ(quantize_weight(32767.99999, 16, &clipped), INT32_MAX);  // rounds into range
  EXPECT_EQ(clipped, 0U);
  EXPECT_EQ(quantize_weight(32768.0, 16, &clipped), INT32_MAX);
  EXPECT_EQ(quantize_weight(-32768.0, 16, &clipped), INT32_MIN);  // exact, not clipped
  EXPECT_EQ(clipped, 1U);
  EXPECT_EQ(quantize_weight(-32768.01, 16, &clipped), INT32_MIN);
  EXPECT_EQ(quantize_weight(1e300, 16, &clipped), INT32_MAX);
  EXPECT_EQ(quantize_weight(-std::numeric_limits<double>::infinity(), 0, &clipped), INT32_MIN);
  EXPECT_EQ(quantize_weight(std::nan(""), 0, &clipped), 0);
  EXPECT_EQ(clipped, 5U);
  EXPECT_EQ(quantize_weight(1e300, 16, nullptr), INT32_MAX);  // null counter allowed
  std::uint32_t full = UINT32_MAX;
  EXPECT_EQ(quantize_weight(1e300, 0, &full), INT32_MAX);
  EXPECT_EQ(full, UINT32_MAX);  // the counter saturates

  // quantize_features counts every saturated feature.
  const LinearWeatherModel m = quantize(make_double_model(1));
  FeatureVector v;
  v.valid_mask = 0xFFFF;
  v.value[0] = 1e9;  // n_echo1 far beyond the training range
  v.value[7] = -1e9;
  QuantizedFeatures q;
  clipped = 0;
  quantize_features(v, m, q, &clipped);
  EXPECT_EQ(clipped, 2U);
  EXPECT_EQ(q.x_q[0], INT32_MAX);
  EXPECT_EQ(q.x_q[7], INT32_MIN);
  // In range of z (+-128) the extreme x_q is not a z saturation.
  EXPECT_EQ(classify(q, m).saturated_features, 0U);

  // Worst-case standardisation: |x_q - mean_q| = 2^32 - 1 times |scale_q| = 2^31 does not
  // overflow the int64 product and saturates z at +-128, counted.
  FeatureScaling worst;
  worst.shift = 0;
  worst.mean_q = INT32_MIN;
  worst.scale_q = INT32_MIN;
  std::uint8_t saturated = 0;
  EXPECT_EQ(standardize(INT32_MAX, worst, &saturated), -kZLimitQ16);
  worst.scale_q = INT32_MAX;
  worst.shift = static_cast<std::uint8_t>(kMaxScaleShift);
  EXPECT_EQ(standardize(INT32_MAX, worst, &saturated), 2);  // (2^32-1)(2^31-1) / 2^62
  worst.shift = 8;
  EXPECT_EQ(standardize(INT32_MAX, worst, &saturated), kZLimitQ16);
  EXPECT_EQ(saturated, 2U);
  LinearWeatherModel sat = m;
  sat.scaling[0] = worst;
  sat.scaling[5] = worst;
  EXPECT_EQ(classify(q, sat).saturated_features, 2U);
}

TEST(WeatherModel, InvalidFeaturesUseTheFillValue) {
  LinearWeatherModel m = quantize(make_double_model(2));
  m.scaling[4].fill_q = m.scaling[4].mean_q + 12345;
  std::mt19937 rng(3);
  FeatureVector v = random_features(rng, 0.0);
  v.valid_mask = static_cast<std::uint16_t>(v.valid_mask & ~(1U << 4));
  v.value[4] = 0.0;
  QuantizedFeatures q;
  quantize_features(v, m, q, nullptr);
  EXPECT_EQ(q.x_q[4], m.scaling[4].mean_q + 12345);
  // Same decision as a valid feature whose value quantises to the fill value.
  FeatureVector same = v;
  same.valid_mask = static_cast<std::uint16_t>(same.valid_mask | (1U << 4));
  same.value[4] = std::ldexp(static_cast<double>(m.scaling[4].fill_q), -m.scaling[4].exponent);
  QuantizedFeatures q2;
  quantize_features(same, m, q2, nullptr);
  EXPECT_EQ(q.x_q, q2.x_q);
  EXPECT_EQ(classify(q, m).score, classify(q2, m).score);
  // With the default fill (the mean) an invalid feature contributes nothing: z = 0.
  EXPECT_EQ(standardize(m.scaling[0].fill_q, m.scaling[0], nullptr), 0);
}

TEST(WeatherModel, ClassifyAgreesWithDoubleReference) {
  const DoubleModel d = make_double_model(42);
  const LinearWeatherModel m = quantize(d);
  std::mt19937 rng(2024);
  constexpr int kSamples = 10000;
  int same = 0;
  double max_error = 0.0;
  double max_bound = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const FeatureVector v = random_features(rng, 0.05);
    QuantizedFeatures q;
    std::uint32_t clipped = 0;
    quantize_features(v, m, q, &clipped);
    ASSERT_EQ(clipped, 0U);
    const WeatherDecision dec = classify(q, m);
    const Reference ref = reference(d, m, v);
    for (std::size_t c = 0; c < kClassCount; ++c) {
      const double err = std::fabs(to_double(dec.score[c]) - ref.score[c]);
      ASSERT_LE(err, ref.bound) << "sample " << i << " class " << c;
      max_error = std::max(max_error, err);
    }
    max_bound = std::max(max_bound, ref.bound);
    const std::size_t expected = argmax(ref.score);
    if (static_cast<std::size_t>(dec.cls) == expected) {
      ++same;
    } else {  // only a near tie may flip
      EXPECT_LE(std::fabs(ref.score[expected] - ref.score[static_cast<std::size_t>(dec.cls)]),
                2.0 * ref.bound);
    }
  }
  const double agreement = static_cast<double>(same) / kSamples;
  std::printf("[ weather  ] decision agreement %d/%d (%.4f %%), max |score error| %.3g "
              "(bound %.3g)\n", same, kSamples, 100.0 * agreement, max_error, max_bound);
  EXPECT_GE(agreement, 0.999);
  EXPECT_LT(max_bound, 1e-3);  // stated bound: |score error| < 1e-3 margin units
}

TEST(WeatherModel, Exp2TableAccuracy) {
  for (std::uint32_t u = 0; u < (32U << 16); u += 37U) {
    const double exact = std::ldexp(std::exp2(-static_cast<double>(u) / 65536.0), 30);
    const double got = exp2_neg_q30(u);
    ASSERT_LE(std::fabs(got - exact), exact * std::ldexp(1.0, -20) + 1.0) << u;
  }
  EXPECT_EQ(exp2_neg_q30(0), 1U << 30);
  EXPECT_EQ(exp2_neg_q30(1U << 16), 1U << 29);
  EXPECT_EQ(exp2_neg_q30(31U << 16), 0U);
}

TEST(WeatherModel, SoftmaxSumsTo65536AndMatchesDouble) {
  const DoubleModel d = make_double_model(5);
  const LinearWeatherModel m = quantize(d);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> margin(-40.0, 40.0);
  for (int i = 0; i < 20000; ++i) {
    std::array<std::int64_t, kClassCount> s{};
    std::array<double, kClassCount> logit{};
    double lmax = -1e300;
    for (std::size_t c = 0; c < kClassCount; ++c) {
      const double x = i < 10 ? 0.0 : margin(rng) * (i % 3 == 0 ? 0.05 : 1.0);
      s[c] = static_cast<std::int64_t>(std::ldexp(x, 32));
      // The model's quantised calibration (log2(e) / T in Q16), in bits: this isolates the
      // fixed-point softmax from the rounding of 1 / T.
      logit[c] = to_double(s[c]) * m.calibration_q16[c] / 65536.0;
      lmax = std::max(lmax, logit[c]);
    }
    double total = 0.0;
    for (double l : logit) total += std::exp2(l - lmax);
    const auto p = calibrated_probabilities(s, m);
    const int sum = p[0] + p[1] + p[2];
    ASSERT_GE(sum, 65536 - 3) << i;
    ASSERT_LE(sum, 65536 + 3) << i;
    for (std::size_t c = 0; c < kClassCount; ++c) {
      const double exact = std::min(65535.0, 65536.0 * std::exp2(logit[c] - lmax) / total);
      ASSERT_LE(std::fabs(p[c] - exact), 2.0) << i << " " << c;
    }
  }
}

TEST(WeatherModel, ConfidenceIsMonotonicInTheMargin) {
  const LinearWeatherModel m = quantize(make_double_model(6));
  std::uint16_t previous = 0;
  for (int k = 0; k <= 4000; ++k) {
    // Class 0 ahead of class 1 by a growing margin, class 2 far behind.
    const double margin = static_cast<double>(k) * 0.01;
    const std::array<std::int64_t, kClassCount> s = {
        static_cast<std::int64_t>(std::ldexp(margin, 32)), 0,
        static_cast<std::int64_t>(std::ldexp(-5.0, 32))};
    const auto p = calibrated_probabilities(s, m);
    ASSERT_GE(p[0], previous) << margin;
    previous = p[0];
  }
  EXPECT_EQ(previous, 65535U);  // certain at a 40-unit margin, saturated
  // classify reports the winner's probability as its confidence.
  QuantizedFeatures q;
  LinearWeatherModel b = m;
  b.classes[2].bias_q16 += 20 << 16;
  const WeatherDecision dec = classify(q, b);
  EXPECT_EQ(dec.cls, WeatherClass::fog);
  EXPECT_EQ(dec.confidence_q16, dec.probability_q16[2]);
}

TEST(WeatherModel, RegressionHeads) {
  LinearWeatherModel m{};
  m.calibration_q16 = {94548, 94548, 94548};
  m.classes[static_cast<std::size_t>(WeatherClass::fog)].bias_q16 = 1 << 16;
  m.log2_mor.bias_q16 = quantize_weight(std::log2(300.0), kWeightFracBits, nullptr);
  m.rain_rate.bias_q16 = quantize_weight(12.5, kWeightFracBits, nullptr);
  QuantizedFeatures q;
  EXPECT_EQ(classify(q, m).mor_m, 0);  // head disabled
  m.regression_heads = kHeadLog2Mor | kHeadRainRate;
  WeatherDecision dec = classify(q, m);
  EXPECT_EQ(dec.cls, WeatherClass::fog);
  EXPECT_NEAR(dec.mor_m, 300, 1);
  EXPECT_EQ(dec.rain_rate_q8, 0U);  // not rain
  m.log2_mor.bias_q16 = 40 << 16;  // clamped to 2^20 m
  EXPECT_EQ(classify(q, m).mor_m, 1 << 20);
  m.log2_mor.bias_q16 = -(3 << 16);  // clamped to 1 m
  EXPECT_EQ(classify(q, m).mor_m, 1);

  m.classes[static_cast<std::size_t>(WeatherClass::rain)].bias_q16 = 2 << 16;
  dec = classify(q, m);
  EXPECT_EQ(dec.cls, WeatherClass::rain);
  EXPECT_EQ(dec.mor_m, 0);
  EXPECT_EQ(dec.rain_rate_q8, 3200U);  // 12.5 mm/h in Q8.8
  m.rain_rate.bias_q16 = -(1 << 16);
  EXPECT_EQ(classify(q, m).rain_rate_q8, 0U);
}

// The interval bounds agree with a double-precision evaluation of point + offset, pass
// through the same clamps, and hold low <= point <= high.
TEST(WeatherModel, IntervalsAgreeWithDoubleReference) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> weight(-0.5, 0.5);
  std::uniform_real_distribution<double> low(-2.0, 0.0);
  std::uniform_real_distribution<double> high(0.0, 2.0);
  std::uniform_real_distribution<double> rain_off(-30.0, 30.0);
  int fog_seen = 0;
  int rain_seen = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    LinearWeatherModel m = quantize(make_double_model(static_cast<std::uint32_t>(trial % 50)));
    m.regression_heads = kHeadLog2Mor | kHeadRainRate | kHeadIntervals;
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      m.log2_mor.weight_q16[f] = quantize_weight(weight(rng), kWeightFracBits, nullptr);
      m.rain_rate.weight_q16[f] = quantize_weight(8.0 * weight(rng), kWeightFracBits, nullptr);
    }
    m.log2_mor.bias_q16 = quantize_weight(std::log2(60.0), kWeightFracBits, nullptr);
    m.rain_rate.bias_q16 = quantize_weight(20.0, kWeightFracBits, nullptr);
    const double rain_low = -std::fabs(rain_off(rng));
    const double rain_high = std::fabs(rain_off(rng));
    m.intervals = {quantize_weight(low(rng), 16, nullptr), quantize_weight(high(rng), 16, nullptr),
                   quantize_weight(rain_low, 16, nullptr), quantize_weight(rain_high, 16, nullptr)};
    ASSERT_TRUE(tables_in_range(m));
    QuantizedFeatures q;
    quantize_features(random_features(rng, 0.05), m, q, nullptr);
    const WeatherDecision d = classify(q, m);
    // Double reference of each head on the device's own z (the z step is tested above).
    std::array<std::int32_t, kFeatureCount> z{};
    for (std::size_t f = 0; f < kFeatureCount; ++f) z[f] = standardize(q.x_q[f], m.scaling[f], nullptr);
    auto head = [&](const LinearHead& h) {
      double y = h.bias_q16 / 65536.0;
      for (std::size_t f = 0; f < kFeatureCount; ++f) y += (h.weight_q16[f] / 65536.0) * (z[f] / 65536.0);
      return y;
    };
    const double off_lo = m.intervals.log2_mor_low_q16 / 65536.0;
    const double off_hi = m.intervals.log2_mor_high_q16 / 65536.0;
    if (d.cls == WeatherClass::fog) {
      ++fog_seen;
      const double y = head(m.log2_mor);
      auto metres = [](double v) { return std::exp2(std::clamp(v, 0.0, 20.0)); };
      EXPECT_NEAR(d.mor_low_m, metres(y + off_lo), 1e-3 * metres(y + off_lo) + 0.51);
      EXPECT_NEAR(d.mor_high_m, metres(y + off_hi), 1e-3 * metres(y + off_hi) + 0.51);
      EXPECT_LE(d.mor_low_m, d.mor_m);
      EXPECT_LE(d.mor_m, d.mor_high_m);
      EXPECT_EQ(d.rain_low_q8, 0U);
    } else if (d.cls == WeatherClass::rain) {
      ++rain_seen;
      const double y = head(m.rain_rate);
      auto q8 = [](double v) { return std::clamp(v * 256.0, 0.0, 65535.0); };
      EXPECT_NEAR(d.rain_low_q8, q8(y + m.intervals.rain_low_q16 / 65536.0), 1.0);
      EXPECT_NEAR(d.rain_high_q8, q8(y + m.intervals.rain_high_q16 / 65536.0), 1.0);
      EXPECT_LE(d.rain_low_q8, d.rain_rate_q8);
      EXPECT_LE(d.rain_rate_q8, d.rain_high_q8);
      EXPECT_EQ(d.mor_high_m, 0);
    } else {
      EXPECT_EQ(d.mor_low_m | d.mor_high_m, 0);
      EXPECT_EQ(d.rain_low_q8 | d.rain_high_q8, 0U);
    }
  }
  EXPECT_GT(fog_seen, 100);
  EXPECT_GT(rain_seen, 100);
}

TEST(WeatherModel, IntervalsOnlyWithTheirFlag) {
  LinearWeatherModel m{};
  m.calibration_q16 = {94548, 94548, 94548};
  m.classes[static_cast<std::size_t>(WeatherClass::fog)].bias_q16 = 1 << 16;
  m.log2_mor.bias_q16 = quantize_weight(std::log2(50.0), kWeightFracBits, nullptr);
  m.regression_heads = kHeadLog2Mor | kHeadRainRate;
  const QuantizedFeatures q;
  WeatherDecision d = classify(q, m);
  EXPECT_NEAR(d.mor_m, 50, 1);
  EXPECT_EQ(d.mor_low_m, 0);  // no interval block in use
  m.intervals.log2_mor_low_q16 = -(1 << 16);  // a factor 2 below
  m.intervals.log2_mor_high_q16 = 1 << 15;    // sqrt(2) above
  m.regression_heads = kHeadLog2Mor | kHeadRainRate | kHeadIntervals;
  d = classify(q, m);
  EXPECT_NEAR(d.mor_low_m, 25, 1);
  EXPECT_NEAR(d.mor_high_m, 71, 1);
  m.intervals.log2_mor_high_q16 = 30 << 16;  // clamped like the point: 2^20 m at most
  EXPECT_FALSE(tables_in_range(m));           // beyond the documented offset range
}

// ---- model file ---------------------------------------------------------------------------

std::vector<std::uint8_t> serialize(const LinearWeatherModel& m, const ModelIdentity& id) {
  std::vector<std::uint8_t> bytes(kModelFileSize + 8);
  std::size_t written = 0;
  EXPECT_EQ(serialize_model(m, id, bytes.data(), bytes.size(), &written), Status::ok);
  EXPECT_EQ(written, kModelFileSize);
  bytes.resize(written);
  return bytes;
}

void reseal(std::vector<std::uint8_t>& bytes) {  // recompute the trailing CRC
  const std::uint32_t crc = crc32(bytes.data(), bytes.size() - 4);
  for (unsigned k = 0; k < 4; ++k) {
    bytes[bytes.size() - 4 + k] = static_cast<std::uint8_t>(crc >> (8 * k));
  }
}

LinearWeatherModel full_model() {
  LinearWeatherModel m = quantize(make_double_model(9));
  m.regression_heads = kHeadLog2Mor | kHeadRainRate;
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    m.log2_mor.weight_q16[f] = static_cast<std::int32_t>(f * 1000) - 7000;
    m.rain_rate.weight_q16[f] = -static_cast<std::int32_t>(f * 333);
  }
  m.log2_mor.bias_q16 = 8 << 16;
  m.rain_rate.bias_q16 = 3 << 16;
  m.regression_heads = kHeadLog2Mor | kHeadRainRate | kHeadIntervals;
  m.intervals = {-40000, 50000, -(5 << 16), 7 << 16};
  return m;
}

TEST(WeatherModelFile, RoundTrip) {
  const LinearWeatherModel m = full_model();
  const ModelIdentity id;
  const std::vector<std::uint8_t> bytes = serialize(m, id);
  EXPECT_EQ(std::memcmp(bytes.data(), "LWXM", 4), 0);
  EXPECT_EQ(bytes[4] | (bytes[5] << 8), kModelFormatVersion);
  LinearWeatherModel back{};
  ASSERT_EQ(parse_model(bytes.data(), bytes.size(), id, &back), ModelCheck::ok);
  EXPECT_EQ(serialize(back, id), bytes);
  EXPECT_EQ(std::memcmp(&back.scaling, &m.scaling, sizeof m.scaling), 0);
  std::mt19937 rng(1);
  for (int i = 0; i < 100; ++i) {
    QuantizedFeatures q;
    quantize_features(random_features(rng, 0.1), m, q, nullptr);
    const WeatherDecision a = classify(q, m);
    const WeatherDecision b = classify(q, back);
    EXPECT_EQ(a.score, b.score);
    EXPECT_EQ(a.mor_m, b.mor_m);
    EXPECT_EQ(a.rain_rate_q8, b.rain_rate_q8);
    EXPECT_EQ(a.mor_low_m, b.mor_low_m);
    EXPECT_EQ(a.mor_high_m, b.mor_high_m);
    EXPECT_EQ(a.rain_low_q8, b.rain_low_q8);
    EXPECT_EQ(a.rain_high_q8, b.rain_high_q8);
  }
  EXPECT_EQ(back.intervals.log2_mor_low_q16, -40000);
  EXPECT_EQ(back.intervals.rain_high_q16, 7 << 16);
}

// The stored identity is read back field by field, and only from a sound file.
TEST(WeatherModelFile, StoredIdentityIsReadBack) {
  ModelIdentity id;
  id.return_mode = vlp16::ReturnMode::dual;
  id.sensor = SensorModel::puck_hires;
  id.dual_counting = DualCounting::distinct;
  id.roi.x_max_mm = 15000;
  id.roi.min_range_mm = 800;
  std::vector<std::uint8_t> bytes = serialize(full_model(), id);
  ModelIdentity back;
  ASSERT_EQ(read_model_identity(bytes.data(), bytes.size(), &back), ModelCheck::ok);
  EXPECT_TRUE(same_identity(back, id));
  EXPECT_EQ(back.roi.x_max_mm, 15000);
  EXPECT_EQ(back.roi.min_range_mm, 800U);
  EXPECT_EQ(back.sensor, SensorModel::puck_hires);
  EXPECT_FALSE(same_identity(back, ModelIdentity{}));
  bytes[20] ^= 0x01;
  EXPECT_EQ(read_model_identity(bytes.data(), bytes.size(), &back), ModelCheck::bad_crc);
  EXPECT_EQ(read_model_identity(bytes.data(), 10, &back), ModelCheck::too_short);
}

TEST(WeatherModelFile, SerializeRefusals) {
  LinearWeatherModel m = full_model();
  std::array<std::uint8_t, kModelFileSize> buf{};
  std::size_t written = 99;
  EXPECT_EQ(serialize_model(m, {}, buf.data(), kModelFileSize - 1, &written), Status::buffer_full);
  EXPECT_EQ(written, 0U);
  EXPECT_EQ(serialize_model(m, {}, nullptr, 1000, &written), Status::invalid_argument);
  m.scaling[3].exponent = 40;
  EXPECT_EQ(serialize_model(m, {}, buf.data(), buf.size(), &written), Status::invalid_argument);
}

TEST(WeatherModelFile, EveryFlippedByteIsRefused) {
  const ModelIdentity id;
  const std::vector<std::uint8_t> good = serialize(full_model(), id);
  for (std::size_t i = 0; i < good.size(); ++i) {
    std::vector<std::uint8_t> bad = good;
    bad[i] = static_cast<std::uint8_t>(bad[i] ^ 0x10U);
    LinearWeatherModel out{};
    out.regression_heads = 0x55;
    const ModelCheck r = parse_model(bad.data(), bad.size(), id, &out);
    const ModelCheck want = i < 4 ? ModelCheck::bad_magic
                                  : (i < 6 ? ModelCheck::unsupported_version : ModelCheck::bad_crc);
    ASSERT_EQ(r, want) << "byte " << i;
    EXPECT_EQ(out.regression_heads, 0x55) << "out untouched on refusal";
  }
}

TEST(WeatherModelFile, WrongSizeMagicVersionAndRanges) {
  const ModelIdentity id;
  std::vector<std::uint8_t> bytes = serialize(full_model(), id);
  for (std::size_t n : {std::size_t{0}, std::size_t{5}, std::size_t{6}, kModelFileSize - 1}) {
    EXPECT_EQ(parse_model(bytes.data(), n, id, nullptr), ModelCheck::too_short) << n;
  }
  EXPECT_EQ(parse_model(nullptr, 1000, id, nullptr), ModelCheck::too_short);
  std::vector<std::uint8_t> longer = bytes;
  longer.push_back(0);
  EXPECT_EQ(parse_model(longer.data(), longer.size(), id, nullptr), ModelCheck::too_long);

  std::vector<std::uint8_t> magic = bytes;
  magic[3] = 'N';
  reseal(magic);
  EXPECT_EQ(parse_model(magic.data(), magic.size(), id, nullptr), ModelCheck::bad_magic);
  std::vector<std::uint8_t> version = bytes;
  version[4] = 4;  // a later format
  reseal(version);
  EXPECT_EQ(parse_model(version.data(), version.size(), id, nullptr),
            ModelCheck::unsupported_version);
  // A format-2 file (no interval block, 16 bytes shorter) is refused by its version.
  std::vector<std::uint8_t> format2(bytes.begin(),
                                    bytes.begin() + static_cast<std::ptrdiff_t>(kModelCoreSize));
  format2[4] = 2;
  format2.resize(kModelCoreSize + 4);
  reseal(format2);
  EXPECT_EQ(parse_model(format2.data(), format2.size(), id, nullptr),
            ModelCheck::unsupported_version);
  // A format-1 file (16 features, 652 bytes) is refused by its version, not misread.
  std::vector<std::uint8_t> format1(bytes.begin(), bytes.begin() + 652 - 4);
  format1[4] = 1;
  format1.resize(652);
  reseal(format1);
  EXPECT_EQ(parse_model(format1.data(), format1.size(), id, nullptr),
            ModelCheck::unsupported_version);

  std::vector<std::uint8_t> range = bytes;
  range[40] = 40;  // exponent of feature 0
  reseal(range);
  EXPECT_EQ(parse_model(range.data(), range.size(), id, nullptr), ModelCheck::out_of_range);
  range = bytes;
  range[42] = 1;  // reserved
  reseal(range);
  EXPECT_EQ(parse_model(range.data(), range.size(), id, nullptr), ModelCheck::out_of_range);
  range = bytes;
  range[11] = 0x0F;  // unknown regression head bit
  reseal(range);
  EXPECT_EQ(parse_model(range.data(), range.size(), id, nullptr), ModelCheck::out_of_range);
}

// The interval block's own checks: low <= 0 <= high, the flag needs both heads, no offsets
// without the flag, the MOR offset within the clamp range.
TEST(WeatherModelFile, IntervalBlockRefusals) {
  const ModelIdentity id;
  const std::vector<std::uint8_t> bytes = serialize(full_model(), id);
  auto with = [&](std::size_t at, std::int32_t value, std::uint8_t heads) {
    std::vector<std::uint8_t> b = bytes;
    for (unsigned k = 0; k < 4; ++k) b[at + k] = static_cast<std::uint8_t>(static_cast<std::uint32_t>(value) >> (8 * k));
    b[11] = heads;
    reseal(b);
    return parse_model(b.data(), b.size(), id, nullptr);
  };
  const std::size_t block = kModelCoreSize;  // after the calibration
  const std::uint8_t all = kHeadLog2Mor | kHeadRainRate | kHeadIntervals;
  EXPECT_EQ(with(block, -40000, all), ModelCheck::ok);
  EXPECT_EQ(with(block, 1, all), ModelCheck::out_of_range);        // MOR low above the point
  EXPECT_EQ(with(block + 4, -1, all), ModelCheck::out_of_range);   // MOR high below it
  EXPECT_EQ(with(block + 8, 1, all), ModelCheck::out_of_range);    // rain low above it
  EXPECT_EQ(with(block + 12, -1, all), ModelCheck::out_of_range);  // rain high below it
  EXPECT_EQ(with(block + 4, (20 << 16) + 1, all), ModelCheck::out_of_range);
  EXPECT_EQ(with(block, -40000, kHeadLog2Mor | kHeadIntervals), ModelCheck::out_of_range);
  EXPECT_EQ(with(block, -40000, kHeadLog2Mor | kHeadRainRate), ModelCheck::out_of_range);
  EXPECT_EQ(with(block, 0, kHeadLog2Mor | kHeadRainRate), ModelCheck::out_of_range);  // others set
}

TEST(WeatherModelFile, MismatchedIdentityIsRefused) {
  const LinearWeatherModel m = full_model();
  const ModelIdentity expected;
  struct Case {
    ModelIdentity trained;
    ModelCheck want;
  };
  std::vector<Case> cases;
  ModelIdentity id;
  id.sensor = SensorModel::puck_hires;
  cases.push_back({id, ModelCheck::sensor_mismatch});
  id = {};
  id.return_mode = vlp16::ReturnMode::dual;
  cases.push_back({id, ModelCheck::return_mode_mismatch});
  id = {};
  id.roi.x_max_mm = 15000;
  cases.push_back({id, ModelCheck::roi_mismatch});
  id = {};
  id.roi.min_range_mm = 500;
  cases.push_back({id, ModelCheck::roi_mismatch});
  id = {};
  id.feature_version = static_cast<std::uint16_t>(kFeatureDefinitionVersion + 1);
  cases.push_back({id, ModelCheck::feature_version_mismatch});
  id = {};
  id.dual_counting = DualCounting::distinct;
  cases.push_back({id, ModelCheck::counting_mismatch});
  for (const Case& c : cases) {
    const std::vector<std::uint8_t> bytes = serialize(m, c.trained);
    LinearWeatherModel out{};
    EXPECT_EQ(parse_model(bytes.data(), bytes.size(), expected, &out), c.want) << to_string(c.want);
    EXPECT_EQ(parse_model(bytes.data(), bytes.size(), c.trained, &out), ModelCheck::ok);
  }
}

TEST(WeatherModelFile, StatusNames) {
  for (int i = 0; i <= static_cast<int>(ModelCheck::counting_mismatch); ++i) {
    const char* name = to_string(static_cast<ModelCheck>(i));
    ASSERT_NE(name, nullptr);
    EXPECT_STRNE(name, "unknown model check") << i;
  }
  EXPECT_STREQ(to_string(WeatherClass::fog), "fog");
}

}  // namespace
}  // namespace lidarwx
