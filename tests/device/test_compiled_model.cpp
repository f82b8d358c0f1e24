// The shipped models as compiled into firmware (CompiledModel, packed novelty tables) decide
// exactly as their full tables (the model file's): expand_model gives those back, and both
// evaluations agree on every field for random frames.
#include <gtest/gtest.h>

#include <random>

#include "lidarwx/models/vlp16_dual.hpp"
#include "lidarwx/models/vlp16_strongest.hpp"
#include "lidarwx/novelty_detector.hpp"
#include "lidarwx/weather_model.hpp"

namespace lidarwx {
namespace {

void expect_same(const NoveltyResult& a, const NoveltyResult& b) {
  EXPECT_EQ(a.assessable, b.assessable);
  EXPECT_EQ(a.reason, b.reason);
  EXPECT_EQ(a.distance_q16, b.distance_q16);
  EXPECT_EQ(a.feature, b.feature);
}

void expect_same(const WeatherDecision& a, const WeatherDecision& b) {
  EXPECT_EQ(a.cls, b.cls);
  EXPECT_EQ(a.score, b.score);
  EXPECT_EQ(a.confidence_q16, b.confidence_q16);
  EXPECT_EQ(a.probability_q16, b.probability_q16);
  EXPECT_EQ(a.mor_m, b.mor_m);
  EXPECT_EQ(a.rain_rate_q8, b.rain_rate_q8);
  EXPECT_EQ(a.mor_low_m, b.mor_low_m);
  EXPECT_EQ(a.mor_high_m, b.mor_high_m);
  EXPECT_EQ(a.rain_low_q8, b.rain_low_q8);
  EXPECT_EQ(a.rain_high_q8, b.rain_high_q8);
  EXPECT_EQ(a.saturated_features, b.saturated_features);
  expect_same(a.novelty, b.novelty);
}

void check_model(const CompiledModel& compiled) {
  ModelImage full;
  expand_model(compiled, &full);
  EXPECT_TRUE(tables_in_range(full.tables));
  EXPECT_TRUE(tables_in_range(compiled.tables, compiled.novelty));
  EXPECT_LT(compiled.novelty.feature_count, kFeatureCount);  // packed: fewer than all
  const NoveltyModel& n = full.tables.novelty;
  ASSERT_NE(n.distance_threshold_q16, 0);

  std::mt19937 rng(1234);
  int not_assessable = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    // Standardised features near a class mean, some far out: every reason occurs.
    const NoveltyGaussian& g = n.classes[static_cast<std::size_t>(trial) % kNoveltyClassCount];
    const double spread = trial % 4 == 0 ? 4.0 : 0.6;
    std::normal_distribution<double> noise(0.0, spread * 65536.0);
    std::array<std::int32_t, kFeatureCount> z{};
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      z[f] = g.mean_q16[f] + static_cast<std::int32_t>(noise(rng));
    }
    const NoveltyResult packed = assess_novelty(z, compiled.novelty);
    expect_same(packed, assess_novelty(z, n));
    not_assessable += packed.assessable ? 0 : 1;
  }
  EXPECT_GT(not_assessable, 100);
  EXPECT_LT(not_assessable, 3900);

  std::uniform_int_distribution<std::int32_t> any(-(1 << 20), 1 << 20);
  for (int trial = 0; trial < 2000; ++trial) {
    QuantizedFeatures q;
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      const FeatureScaling& s = full.tables.scaling[f];
      q.x_q[f] = trial % 2 == 0 ? s.mean_q + any(rng) / 8 : any(rng) * 64;
    }
    expect_same(classify(q, compiled.tables, compiled.novelty), classify(q, full.tables));
  }
}

TEST(CompiledModel, StrongestDecidesAsItsFullTables) { check_model(models::kVlp16Strongest); }

TEST(CompiledModel, DualDecidesAsItsFullTables) { check_model(models::kVlp16Dual); }

TEST(CompiledModel, ExpandedNoveltyKeepsOnlyTheListedFeatures) {
  for (const CompiledModel* m : {&models::kVlp16Strongest, &models::kVlp16Dual}) {
    ModelImage full;
    expand_model(*m, &full);
    const NoveltyView& v = m->novelty;
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      bool listed = false;
      for (std::size_t p = 0; p < v.feature_count; ++p) {
        listed = listed || v.features[p] == f;
      }
      for (const NoveltyGaussian& g : full.tables.novelty.classes) {
        if (!listed) {
          EXPECT_EQ(g.whiten_q16[novelty_triangle_index(f, f)], 0) << "feature " << f;
          EXPECT_EQ(g.mean_q16[f], 0) << "feature " << f;
        }
      }
    }
  }
}

TEST(CompiledModel, AViewOfTheFullTablesIsInRangeAsTheTables) {
  NoveltyModel n;
  EXPECT_TRUE(novelty_in_range(novelty_view(n)));
  n.classes[1].whiten_q16[novelty_triangle_index(5, 3)] = 7;  // row of an inactive feature
  EXPECT_FALSE(novelty_in_range(n));
  EXPECT_FALSE(novelty_in_range(novelty_view(n)));
  const NoveltyModel empty;
  NoveltyView bad = novelty_view(empty);
  EXPECT_TRUE(novelty_in_range(bad));
  bad.z_min_q16 = nullptr;
  EXPECT_FALSE(novelty_in_range(bad));
}

}  // namespace
}  // namespace lidarwx
