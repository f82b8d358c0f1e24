// The novelty checks (novelty_detector.hpp): the fixed-point distance against a double
// reference, the range check, saturation, the model-file block and classify()'s contract.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "lidarwx/crc32.hpp"
#include "lidarwx/novelty_detector.hpp"
#include "lidarwx/weather_model.hpp"

namespace lidarwx {
namespace {

std::int32_t q16(double v) { return quantize_weight(v, 16, nullptr); }

/// Random Gaussians: means in [-3, 3], whitening with diagonals in [0.2, 3], off-diagonals
/// in [-1, 1], every value exactly representable in Q16.16.
NoveltyModel random_model(std::mt19937& rng) {
  std::uniform_real_distribution<double> mean(-3.0, 3.0);
  std::uniform_real_distribution<double> diag(0.2, 3.0);
  std::uniform_real_distribution<double> off(-1.0, 1.0);
  NoveltyModel m;
  m.distance_threshold_q16 = q16(100.0);
  m.z_min_q16.fill(-kZLimitQ16);
  m.z_max_q16.fill(kZLimitQ16);
  for (NoveltyGaussian& g : m.classes) {
    for (std::int32_t& v : g.mean_q16) v = q16(mean(rng));
    for (std::size_t i = 0; i < kFeatureCount; ++i) {
      for (std::size_t j = 0; j <= i; ++j) {
        g.whiten_q16[novelty_triangle_index(i, j)] = q16(i == j ? diag(rng) : off(rng) / 4.0);
      }
    }
  }
  return m;
}

double reference_distance(const NoveltyModel& m, const std::array<std::int32_t, kFeatureCount>& z,
                          std::size_t* top_row) {
  double best = std::numeric_limits<double>::infinity();
  for (const NoveltyGaussian& g : m.classes) {
    double d2 = 0.0;
    double top = -1.0;
    std::size_t row = 0;
    for (std::size_t i = 0; i < kFeatureCount; ++i) {
      double y = 0.0;
      for (std::size_t j = 0; j <= i; ++j) {
        y += g.whiten_q16[novelty_triangle_index(i, j)] / 65536.0 * ((z[j] - g.mean_q16[j]) / 65536.0);
      }
      d2 += y * y;
      if (y * y > top) {
        top = y * y;
        row = i;
      }
    }
    if (d2 < best) {
      best = d2;
      *top_row = row;
    }
  }
  return best;
}

TEST(NoveltyDetector, DistanceAgreesWithDoubleReference) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> zd(-6.0, 6.0);
  double worst_relative = 0.0;
  std::size_t rows_equal = 0;
  constexpr int kCases = 2000;
  for (int k = 0; k < kCases; ++k) {
    const NoveltyModel m = random_model(rng);
    std::array<std::int32_t, kFeatureCount> z{};
    for (std::int32_t& v : z) v = q16(zd(rng));
    std::size_t row = 0;
    const double want = reference_distance(m, z, &row);
    const NoveltyResult got = assess_novelty(z, m);
    const double have = got.distance_q16 / 65536.0;
    if (want < 32767.0) {  // below the Q16.16 saturation
      const double rel = std::fabs(have - want) / std::max(1.0, want);
      worst_relative = std::max(worst_relative, rel);
      ASSERT_LT(rel, 1e-4) << "case " << k << ": " << have << " vs " << want;
      if (std::fabs(want - 100.0) > 1e-2) {  // away from the threshold: the same verdict
        EXPECT_EQ(got.assessable, want <= 100.0) << "case " << k;
      }
    } else {
      EXPECT_EQ(got.distance_q16, INT32_MAX);
    }
    rows_equal += got.feature == row ? 1U : 0U;
  }
  // The row with the largest term: equal except for near-ties between rows.
  EXPECT_GE(rows_equal, static_cast<std::size_t>(kCases * 99 / 100));
  std::printf("novelty distance: worst relative error %.2e, top row equal %zu/%d\n",
              worst_relative, rows_equal, kCases);
}

// The device skips inactive features (W(f, f) = 0, zero row and column). Against the
// straight full-triangle sum in the same integer arithmetic: bit for bit the same distance
// and the same top row, whatever subset is inactive.
TEST(NoveltyDetector, InactiveFeaturesAreSkippedBitExactly) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> zd(-6.0, 6.0);
  std::bernoulli_distribution inactive(0.6);
  for (int k = 0; k < 500; ++k) {
    NoveltyModel m = random_model(rng);
    for (NoveltyGaussian& g : m.classes) {
      for (std::size_t f = 0; f < kFeatureCount; ++f) {
        if (k % 50 != 0 && !inactive(rng)) continue;  // every 50th case: all inactive
        for (std::size_t j = 0; j < kFeatureCount; ++j) {
          g.whiten_q16[j <= f ? novelty_triangle_index(f, j) : novelty_triangle_index(j, f)] = 0;
        }
      }
    }
    ASSERT_TRUE(novelty_in_range(m));
    std::array<std::int32_t, kFeatureCount> z{};
    for (std::int32_t& v : z) v = q16(zd(rng));
    std::int64_t best = INT64_MAX;
    std::size_t best_row = 0;
    for (const NoveltyGaussian& g : m.classes) {
      std::int64_t d2 = 0, top = -1;
      std::size_t row = 0;
      for (std::size_t i = 0; i < kFeatureCount; ++i) {
        std::int64_t acc = 0;
        for (std::size_t j = 0; j <= i; ++j) {
          acc += static_cast<std::int64_t>(g.whiten_q16[novelty_triangle_index(i, j)]) *
                 (static_cast<std::int64_t>(z[j]) - g.mean_q16[j]);
        }
        std::int64_t y = (acc >> 16) + ((acc >> 15) & 1);
        y = std::clamp<std::int64_t>(y, -kNoveltyYLimitQ16, kNoveltyYLimitQ16);
        d2 += y * y;
        if (y * y > top) {
          top = y * y;
          row = i;
        }
      }
      if (d2 < best) {
        best = d2;
        best_row = row;
      }
    }
    const std::int64_t want_q16 = (best >> 16) + ((best >> 15) & 1);
    const NoveltyResult got = assess_novelty(z, m);
    ASSERT_EQ(got.distance_q16, want_q16 > INT32_MAX ? INT32_MAX : want_q16) << "case " << k;
    ASSERT_EQ(got.feature, best_row) << "case " << k;
  }
}

TEST(NoveltyDetector, NearestClassDecides) {
  NoveltyModel m;
  m.distance_threshold_q16 = q16(4.0);
  m.z_min_q16.fill(-kZLimitQ16);
  m.z_max_q16.fill(kZLimitQ16);
  for (std::size_t c = 0; c < kNoveltyClassCount; ++c) {
    for (std::size_t i = 0; i < kFeatureCount; ++i) {
      m.classes[c].whiten_q16[novelty_triangle_index(i, i)] = q16(1.0);
    }
    m.classes[c].mean_q16[0] = q16(10.0 * static_cast<double>(c));  // 0, 10, 20 on feature 0
  }
  std::array<std::int32_t, kFeatureCount> z{};
  z[0] = q16(19.0);  // 1 from class 2
  NoveltyResult r = assess_novelty(z, m);
  EXPECT_TRUE(r.assessable);
  EXPECT_EQ(r.distance_q16, q16(1.0));
  EXPECT_EQ(r.feature, 0U);
  z[0] = q16(5.0);  // 5 from classes 0 and 1: d^2 = 25 > 4
  z[3] = q16(1.0);
  r = assess_novelty(z, m);
  EXPECT_FALSE(r.assessable);
  EXPECT_EQ(r.reason, NoveltyReason::distance);
  EXPECT_EQ(r.distance_q16, q16(26.0));
  EXPECT_EQ(r.feature, 0U);
}

TEST(NoveltyDetector, FeatureRangeIsReportedFirstWithTheFurthestFeature) {
  std::mt19937 rng(3);
  NoveltyModel m = random_model(rng);
  m.distance_threshold_q16 = INT32_MAX;  // the distance never trips
  m.z_min_q16.fill(q16(-5.0));
  m.z_max_q16.fill(q16(5.0));
  std::array<std::int32_t, kFeatureCount> z{};
  EXPECT_TRUE(assess_novelty(z, m).assessable);
  z[4] = q16(6.0);
  z[kFeatureCount - 1] = q16(-7.5);  // further outside
  const NoveltyResult r = assess_novelty(z, m);
  EXPECT_FALSE(r.assessable);
  EXPECT_EQ(r.reason, NoveltyReason::feature_range);
  EXPECT_EQ(r.feature, kFeatureCount - 1);
  z[kFeatureCount - 1] = q16(-5.0);  // on the bound: inside
  EXPECT_EQ(assess_novelty(z, m).feature, 4U);
}

TEST(NoveltyDetector, ExtremeTablesSaturateWithoutOverflow) {
  NoveltyModel m;
  m.distance_threshold_q16 = 1;
  m.z_min_q16.fill(-kZLimitQ16);
  m.z_max_q16.fill(kZLimitQ16);
  for (NoveltyGaussian& g : m.classes) {
    g.mean_q16.fill(-kNoveltyMeanLimitQ16);
    g.whiten_q16.fill(INT32_MAX);
  }
  std::array<std::int32_t, kFeatureCount> z{};
  z.fill(kZLimitQ16);
  const NoveltyResult r = assess_novelty(z, m);  // UBSan would flag an overflow here
  EXPECT_EQ(r.distance_q16, INT32_MAX);
  EXPECT_FALSE(r.assessable);
  EXPECT_EQ(r.reason, NoveltyReason::distance);
}

TEST(NoveltyDetector, ZeroThresholdSwitchesTheCheckOff) {
  NoveltyModel m;  // all zero: the shipped tables of a model without novelty
  std::array<std::int32_t, kFeatureCount> z{};
  z.fill(kZLimitQ16);
  const NoveltyResult r = assess_novelty(z, m);
  EXPECT_TRUE(r.assessable);
  EXPECT_EQ(r.reason, NoveltyReason::none);
  EXPECT_EQ(r.distance_q16, 0);
}

TEST(NoveltyDetector, TableRanges) {
  NoveltyModel m;
  EXPECT_TRUE(novelty_in_range(m));
  m.distance_threshold_q16 = -1;
  EXPECT_FALSE(novelty_in_range(m));
  m = NoveltyModel{};
  m.z_min_q16[2] = 1;  // above z_max
  EXPECT_FALSE(novelty_in_range(m));
  m = NoveltyModel{};
  m.classes[1].mean_q16[0] = kNoveltyMeanLimitQ16 + 1;
  EXPECT_FALSE(novelty_in_range(m));
  m.classes[1].mean_q16[0] = -kNoveltyMeanLimitQ16;
  EXPECT_TRUE(novelty_in_range(m));
  // An inactive feature (zero diagonal) with a weight left in its row or its column.
  m = NoveltyModel{};
  m.classes[2].whiten_q16[novelty_triangle_index(5, 3)] = 1;  // row 5; W(5, 5) = 0
  EXPECT_FALSE(novelty_in_range(m));
  m.classes[2].whiten_q16[novelty_triangle_index(5, 5)] = 1;  // feature 5 active: fine,
  m.classes[2].whiten_q16[novelty_triangle_index(3, 3)] = 0;  // but W(5, 3) is in column 3
  EXPECT_FALSE(novelty_in_range(m));
  m.classes[2].whiten_q16[novelty_triangle_index(3, 3)] = 1;
  EXPECT_TRUE(novelty_in_range(m));
}

// classify(): a frame the novelty check refuses carries no confidence and no quantities.
TEST(NoveltyDetector, NotAssessableFrameHasNoConfidentClass) {
  LinearWeatherModel m{};
  for (FeatureScaling& s : m.scaling) {
    s.scale_q = 1 << 16;  // z = x in Q16.16 for exponent 0 and shift 16
  }
  m.calibration_q16 = {94548, 94548, 94548};
  m.classes[static_cast<std::size_t>(WeatherClass::fog)].bias_q16 = 20 << 16;  // certain fog
  m.regression_heads = kHeadLog2Mor | kHeadRainRate;
  m.log2_mor.bias_q16 = 6 << 16;
  m.novelty.distance_threshold_q16 = q16(50.0);
  m.novelty.z_min_q16.fill(-kZLimitQ16);
  m.novelty.z_max_q16.fill(kZLimitQ16);
  for (NoveltyGaussian& g : m.novelty.classes) {
    for (std::size_t i = 0; i < kFeatureCount; ++i) g.whiten_q16[novelty_triangle_index(i, i)] = q16(1.0);
  }
  QuantizedFeatures q{};
  WeatherDecision d = classify(q, m);
  ASSERT_TRUE(d.novelty.assessable);
  EXPECT_EQ(d.cls, WeatherClass::fog);
  EXPECT_GT(d.confidence_q16, 65000U);
  EXPECT_EQ(d.mor_m, 64);
  q.x_q[5] = 8 << 16;  // d^2 = 64 > 50
  d = classify(q, m);
  EXPECT_FALSE(d.novelty.assessable);
  EXPECT_EQ(d.novelty.reason, NoveltyReason::distance);
  EXPECT_EQ(d.novelty.feature, 5U);
  EXPECT_EQ(d.confidence_q16, 0U);
  EXPECT_EQ(d.mor_m, 0);
  EXPECT_EQ(d.rain_rate_q8, 0U);
}

// ---- the model-file block -------------------------------------------------------------------

std::vector<std::uint8_t> file_of(const LinearWeatherModel& m) {
  std::vector<std::uint8_t> bytes(kModelFileSize);
  std::size_t written = 0;
  EXPECT_EQ(serialize_model(m, {}, bytes.data(), bytes.size(), &written), Status::ok);
  EXPECT_EQ(written, kModelFileSize);
  return bytes;
}

void put_i32(std::vector<std::uint8_t>& b, std::size_t at, std::int32_t v) {
  for (unsigned k = 0; k < 4; ++k) b[at + k] = static_cast<std::uint8_t>(static_cast<std::uint32_t>(v) >> (8 * k));
}

void reseal(std::vector<std::uint8_t>& b) {
  put_i32(b, b.size() - 4, static_cast<std::int32_t>(crc32(b.data(), b.size() - 4)));
}

LinearWeatherModel model_with_novelty() {
  std::mt19937 rng(5);
  LinearWeatherModel m{};
  m.novelty = random_model(rng);
  m.novelty.z_min_q16.fill(q16(-9.0));
  m.novelty.z_max_q16.fill(q16(9.5));
  return m;
}

TEST(NoveltyModelFile, BlockRoundTripsAtItsDocumentedOffset) {
  const LinearWeatherModel m = model_with_novelty();
  const std::vector<std::uint8_t> bytes = file_of(m);
  EXPECT_EQ(kModelFileSize, kModelNoveltyOffset + kNoveltyBlockSize + 4);
  // docs/model-format.md: the block starts with the threshold at kModelCoreSize.
  std::int32_t threshold = 0;
  std::memcpy(&threshold, bytes.data() + kModelNoveltyOffset, 4);  // little-endian host
  EXPECT_EQ(threshold, m.novelty.distance_threshold_q16);
  LinearWeatherModel back{};
  ASSERT_EQ(parse_model(bytes.data(), bytes.size(), {}, &back), ModelCheck::ok);
  EXPECT_EQ(back.novelty.distance_threshold_q16, m.novelty.distance_threshold_q16);
  EXPECT_EQ(back.novelty.z_min_q16, m.novelty.z_min_q16);
  EXPECT_EQ(back.novelty.z_max_q16, m.novelty.z_max_q16);
  for (std::size_t c = 0; c < kNoveltyClassCount; ++c) {
    EXPECT_EQ(back.novelty.classes[c].mean_q16, m.novelty.classes[c].mean_q16);
    EXPECT_EQ(back.novelty.classes[c].whiten_q16, m.novelty.classes[c].whiten_q16);
  }
}

TEST(NoveltyModelFile, BadBlockValuesAreOutOfRange) {
  const std::vector<std::uint8_t> good = file_of(model_with_novelty());
  const std::size_t block = kModelNoveltyOffset;
  struct Case {
    const char* what;
    std::size_t offset;
    std::int32_t value;
  };
  const Case cases[] = {
      {"negative threshold", block, -1},
      {"z_min of feature 0 above its z_max", block + 4, q16(10.0)},
      {"z_max of the last feature below its z_min", block + 4 + 8 * (kFeatureCount - 1) + 4, q16(-10.0)},
      {"mean of class 0 beyond 128", block + 4 + 8 * kFeatureCount, kNoveltyMeanLimitQ16 + 1},
      {"mean of class 2 beyond -128",
       block + 4 + 8 * kFeatureCount + 2 * 4 * (kFeatureCount + kNoveltyTriangle) + 4 * 3,
       INT32_MIN},
      {"feature 3 of class 0 inactive (W(3, 3) = 0) with weights left in its row and column",
       block + 4 + 8 * kFeatureCount + 4 * kFeatureCount + 4 * novelty_triangle_index(3, 3), 0},
  };
  for (const Case& c : cases) {
    std::vector<std::uint8_t> bad = good;
    put_i32(bad, c.offset, c.value);
    reseal(bad);
    LinearWeatherModel out{};
    out.regression_heads = 0x55;
    EXPECT_EQ(parse_model(bad.data(), bad.size(), {}, &out), ModelCheck::out_of_range) << c.what;
    EXPECT_EQ(out.regression_heads, 0x55) << c.what;
  }
}

TEST(NoveltyModelFile, FormatVersionTwoIsRefused) {
  std::vector<std::uint8_t> v2 = file_of(model_with_novelty());
  v2[4] = 2;
  v2[5] = 0;
  reseal(v2);
  EXPECT_EQ(parse_model(v2.data(), v2.size(), {}, nullptr), ModelCheck::unsupported_version);
  // A version 2 file had no novelty block: 1300 bytes for 34 features.
  v2.resize(kModelCoreSize + 4);
  reseal(v2);
  EXPECT_EQ(parse_model(v2.data(), v2.size(), {}, nullptr), ModelCheck::unsupported_version);
  ModelIdentity id;
  EXPECT_EQ(read_model_identity(v2.data(), v2.size(), &id), ModelCheck::unsupported_version);
}

}  // namespace
}  // namespace lidarwx
