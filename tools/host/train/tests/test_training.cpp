// Host training: a separable synthetic dataset, grouped CV, model files, determinism.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "lidarwx/train/training.hpp"

namespace lidarwx::train {
namespace {

namespace fs = std::filesystem;

/// Three well-separated Gaussian clusters in features 0..2, noise elsewhere.
std::string write_dataset() {
  const fs::path dir = fs::temp_directory_path() / ("lidarwx_train_" + std::to_string(getpid()));
  fs::create_directories(dir / "dual");
  std::ofstream out(dir / "dual" / "frames.csv");
  out << "source,split,condition,mor_m,rain_mm_h,frame,complete,start_time";
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    out << ',' << feature_name(static_cast<Feature>(f));
  }
  out << ",valid_mask\n";
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  const char* sources[] = {"a", "b", "c", "d", "e", "t1", "t2"};
  out.precision(17);
  for (int s = 0; s < 7; ++s) {
    const char* split = s < 5 ? "train" : "test";
    for (std::size_t c = 0; c < kClassCount; ++c) {
      for (int i = 0; i < 12; ++i) {
        out << sources[s] << ',' << split << ',' << to_string(static_cast<WeatherClass>(c))
            << ",0,0," << i << ',' << (i == 11 ? 0 : 1) << ",0";
        for (std::size_t f = 0; f < kFeatureCount; ++f) {
          const double centre = f < 3 ? (f == c ? 50.0 : 10.0) : 100.0;
          out << ',' << centre + (f < 3 ? 1.0 : 5.0) * noise(rng);
        }
        out << ",65535\n";
      }
    }
  }
  return dir.string();
}

class Training : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = write_dataset();
    std::string error;
    ASSERT_TRUE(read_frames(dir_ + "/dual/frames.csv", &all_, &error)) << error;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string dir_;
  static std::vector<Frame> all_;
};
std::string Training::dir_;
std::vector<Frame> Training::all_;

std::vector<std::uint8_t> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST_F(Training, ReadsCompleteFramesOnly) {
  EXPECT_EQ(all_.size(), 7U * 3U * 11U);
}

TEST_F(Training, SeparableDataReachesMeanIouOneOnTheTestSplit) {
  const TrainResult result = train_model(select_split(all_, "train"));
  EXPECT_EQ(result.cv.size(), kCostGrid.size() * kFeatureSets.size());
  // The classes differ only in three of the paper's features: the counts alone cannot
  // separate them, so cross-validation must choose a set with the paper's features: the
  // smaller of the two, paper-isolated (the version-4 additions carry no extra signal here).
  EXPECT_EQ(result.features, FeatureSet::paper_isolated);
  EXPECT_EQ(result.clipped, 0U);
  const std::vector<Frame> test = select_split(all_, "test");
  const EvalResult eval = evaluate(result.device, test, &result.float_model);
  EXPECT_EQ(eval.frames, test.size());
  EXPECT_DOUBLE_EQ(eval.device.mean_iou(), 1.0);
  EXPECT_EQ(eval.agreement, eval.frames);
  // The not-assessable column against the device's own verdicts, frame by frame.
  std::array<std::size_t, kClassCount> refused{};
  for (const Frame& f : test) {
    QuantizedFeatures q;
    quantize_features(f.features, result.device, q, nullptr);
    if (!classify(q, result.device).novelty.assessable) {
      ++refused[static_cast<std::size_t>(f.cls)];
    }
  }
  for (std::size_t t = 0; t < kClassCount; ++t) {
    std::size_t row = 0;
    for (const std::size_t n : eval.reported[t]) row += n;
    EXPECT_EQ(row, eval.device.samples(t));
    EXPECT_EQ(eval.not_assessable(t), refused[t]);
  }

  // Every feature far outside the training range: each frame is reported not assessable,
  // apart from the argmax table, and no MOR or rain-rate error is scored on such frames.
  std::vector<Frame> unlike = test;
  for (Frame& f : unlike) {
    for (double& x : f.features.value) x = 1000.0 + 50.0 * x;
  }
  const EvalResult odd = evaluate(result.device, unlike, &result.float_model);
  ASSERT_EQ(odd.frames, unlike.size());
  for (std::size_t t = 0; t < kClassCount; ++t) {
    EXPECT_EQ(odd.reported[t][kClassCount], odd.device.samples(t)) << "class " << t;
  }
  EXPECT_TRUE(odd.mor_mae.empty());
  EXPECT_TRUE(odd.rain_mae.empty());
}

// Two folds: the leave-one-out scores are the other fold's mean IoU, so the jackknife
// error is half their difference.
TEST(JackknifeStandardError, IsHalfTheDifferenceForTwoFoldsAndZeroWhenFoldsAgree) {
  Confusion right, wrong;
  for (std::size_t c = 0; c < kClassCount; ++c) {
    const auto k = static_cast<WeatherClass>(c);
    right.add(k, k);
    right.add(k, k);
    wrong.add(k, k);
    wrong.add(k, c == 0 ? WeatherClass::rain : k);  // one clear frame called rain
  }
  const double wrong_iou = (1.0 / 2.0 + 2.0 / 3.0 + 1.0) / 3.0;
  ASSERT_NEAR(wrong.mean_iou(), wrong_iou, 1e-12);
  EXPECT_NEAR(jackknife_standard_error({right, wrong}), (1.0 - wrong_iou) / 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(jackknife_standard_error({right, right, right}), 0.0);
  EXPECT_DOUBLE_EQ(jackknife_standard_error({wrong}), 0.0);
  EXPECT_DOUBLE_EQ(jackknife_standard_error({}), 0.0);
}

// The margins are the measured standard errors, not a fixed 0.01: with an error of 0.03 the
// SVM's 0.975 does not beat softmax's 0.96, and softmax's 0.94 at C = 0.1 is within one
// error of its best; with an error of 0.005 the SVM wins, at its best C.
TEST(ChooseModel, UsesOneStandardErrorOfTheBestForFamilyAndCost) {
  const std::vector<CvScore> noisy = {
      {Classifier::svm, 0.1, 0.90, 0.01},     {Classifier::svm, 1.0, 0.975, 0.01},
      {Classifier::softmax, 0.01, 0.80, 0.03}, {Classifier::softmax, 0.1, 0.94, 0.03},
      {Classifier::softmax, 1.0, 0.96, 0.03}};
  EXPECT_EQ(choose_model(noisy), 3U);
  std::vector<CvScore> tight = noisy;
  for (CvScore& s : tight) s.standard_error = 0.005;
  EXPECT_EQ(choose_model(tight), 1U);
  const std::vector<CvScore> svm_only = {{Classifier::svm, 0.1, 0.97, 0.0},
                                         {Classifier::svm, 1.0, 0.98, 0.02}};
  EXPECT_EQ(choose_model(svm_only), 0U);
  // Within the error, fewer features wins over a smaller C.
  const std::vector<CvScore> sets = {
      {Classifier::softmax, 0.1, 0.95, 0.02, FeatureSet::all},
      {Classifier::softmax, 1.0, 0.96, 0.02, FeatureSet::all},
      {Classifier::softmax, 10.0, 0.945, 0.02, FeatureSet::isolated_returns},
      {Classifier::softmax, 0.1, 0.90, 0.02, FeatureSet::isolated_returns}};
  EXPECT_EQ(choose_model(sets), 2U);
}

TEST_F(Training, ChoosesTheSmallestCostWithinOneStandardErrorOfTheBest) {
  const TrainResult result = train_model(select_split(all_, "train"), Classifier::best);
  const CvScore* best = nullptr;
  for (const CvScore& s : result.cv) {
    if (s.classifier == result.classifier && (best == nullptr || s.mean_iou > best->mean_iou)) {
      best = &s;
    }
  }
  ASSERT_NE(best, nullptr);
  double smallest = 0.0;
  for (const CvScore& s : result.cv) {
    EXPECT_GE(s.standard_error, 0.0);
    if (s.classifier == result.classifier && s.mean_iou >= best->mean_iou - best->standard_error &&
        smallest == 0.0) {
      smallest = s.cost;
    }
  }
  EXPECT_EQ(result.cost, smallest);
}

TEST_F(Training, AFeatureOutsideTheSetGetsWeightZero) {
  const std::vector<Frame> frames = select_split(all_, "train");
  for (const FloatModel& m : {fit(frames, 1.0, FeatureSet::isolated_returns),
                              fit_softmax(frames, 1.0, FeatureSet::isolated_returns)}) {
    for (std::size_t c = 0; c < kClassCount; ++c) {
      for (std::size_t f = 0; f < kPaperFeatureCount; ++f) {
        EXPECT_EQ(m.weight[c][f], 0.0) << "class " << c << " feature " << f;
      }
    }
    EXPECT_NE(m.inv_std[0], 0.0);  // the standardisation still covers every feature
  }
  EXPECT_FALSE(uses(FeatureSet::isolated_returns, kPaperFeatureCount - 1));
  EXPECT_TRUE(uses(FeatureSet::isolated_returns, kPaperFeatureCount));
  EXPECT_TRUE(uses(FeatureSet::all, 0));
  EXPECT_TRUE(uses(FeatureSet::paper_isolated, 0));
  EXPECT_TRUE(uses(FeatureSet::paper_isolated, kFirstRobustFeature - 1));
  EXPECT_FALSE(uses(FeatureSet::paper_isolated, kFirstRobustFeature));
  // intensity-free: the any-intensity counts and the attenuation features of bands 0..2.
  std::size_t intensity_free = 0;
  for (std::size_t f = 0; f < kFeatureCount; ++f) intensity_free += uses(FeatureSet::intensity_free, f);
  EXPECT_EQ(intensity_free, 13U);
  EXPECT_TRUE(uses(FeatureSet::intensity_free, static_cast<std::size_t>(Feature::iso1_r0)));
  EXPECT_TRUE(uses(FeatureSet::intensity_free, static_cast<std::size_t>(Feature::far_share_40m)));
  EXPECT_FALSE(uses(FeatureSet::intensity_free, static_cast<std::size_t>(Feature::empty_band3)));
  EXPECT_FALSE(uses(FeatureSet::intensity_free, static_cast<std::size_t>(Feature::rel_intensity)));
  EXPECT_FALSE(uses(FeatureSet::intensity_free, static_cast<std::size_t>(Feature::iso1_r0_i0)));
}

TEST_F(Training, GroupedFoldsNeverSplitASource) {
  const std::vector<Frame> frames = select_split(all_, "train");
  const std::vector<Fold> folds = source_folds(frames);
  ASSERT_EQ(folds.size(), 5U);
  for (const Fold& fold : folds) {
    std::set<std::string> train_sources, validation_sources;
    for (const std::size_t i : fold.train) train_sources.insert(frames[i].source);
    for (const std::size_t i : fold.validation) validation_sources.insert(frames[i].source);
    EXPECT_EQ(validation_sources, std::set<std::string>{fold.source});
    EXPECT_EQ(train_sources.count(fold.source), 0U);
    EXPECT_EQ(fold.train.size() + fold.validation.size(), frames.size());
  }
}

TEST_F(Training, ModelFileParsesRoundTripsAndIsDeterministic) {
  const ModelIdentity identity = training_identity(vlp16::ReturnMode::dual);
  const std::string first = dir_ + "/first.lwxm", second = dir_ + "/second.lwxm";
  std::string error;
  ASSERT_TRUE(write_model_file(first, train_model(select_split(all_, "train")).device, identity, &error));
  ASSERT_TRUE(write_model_file(second, train_model(select_split(all_, "train")).device, identity, &error));
  EXPECT_EQ(file_bytes(first), file_bytes(second));
  EXPECT_EQ(file_bytes(first).size(), kModelFileSize);
  LinearWeatherModel parsed{};
  ASSERT_TRUE(read_model_file(first, identity, &parsed, &error)) << error;
  const std::string again = dir_ + "/again.lwxm";
  ASSERT_TRUE(write_model_file(again, parsed, identity, &error));
  EXPECT_EQ(file_bytes(again), file_bytes(first));
}

TEST_F(Training, EvalRefusesAModelOfAnotherReturnMode) {
  const std::string path = dir_ + "/dual.lwxm";
  std::string error;
  ASSERT_TRUE(write_model_file(path, train_model(select_split(all_, "train")).device,
                               training_identity(vlp16::ReturnMode::dual), &error));
  LinearWeatherModel parsed{};
  EXPECT_FALSE(read_model_file(path, training_identity(vlp16::ReturnMode::strongest), &parsed, &error));
  EXPECT_NE(error.find(to_string(ModelCheck::return_mode_mismatch)), std::string::npos) << error;
}

// ---- intervals -------------------------------------------------------------------------

TEST(Intervals, QuantileInterpolatesAndOffsetsKeepThePointInside) {
  EXPECT_DOUBLE_EQ(quantile({5, 1, 4, 2, 3}, 0.1), 1.4);  // numpy: 1 + 0.4 * (2 - 1)
  EXPECT_DOUBLE_EQ(quantile({5, 1, 4, 2, 3}, 0.9), 4.6);
  EXPECT_DOUBLE_EQ(quantile({7}, 0.3), 7.0);
  EXPECT_DOUBLE_EQ(quantile({}, 0.5), 0.0);
  const IntervalOffsets biased = interval_offsets({1.0, 2.0, 3.0, 4.0, 5.0});
  EXPECT_DOUBLE_EQ(biased.low, 0.0);  // every truth above the point: low clamped to 0
  EXPECT_DOUBLE_EQ(biased.high, 4.6);
}

TEST(Intervals, CoverageCountsTruthsInsideAndTheMedianFactor) {
  const std::vector<IntervalSample> samples = {
      {20, 20, 10, 40, 20},   // inside, factor 1
      {20, 20, 25, 40, 30},   // below the interval, factor 1.5
      {20, 20, 10, 20, 10},   // on the upper bound: inside, factor 2
      {60, 60, 30, 50, 40},   // above, factor 1.5
  };
  const CoverageReport r = coverage_of(samples);
  ASSERT_EQ(r.levels.size(), 2U);
  EXPECT_EQ(r.levels[0].level, 20);
  EXPECT_EQ(r.levels[0].frames, 3U);
  EXPECT_EQ(r.levels[0].covered, 2U);
  EXPECT_DOUBLE_EQ(r.levels[0].median_factor_error, 1.5);
  EXPECT_EQ(r.levels[1].covered, 0U);
  EXPECT_EQ(r.total.frames, 4U);
  EXPECT_EQ(r.total.covered, 2U);
  EXPECT_DOUBLE_EQ(r.total.median_factor_error, 1.5);
  EXPECT_DOUBLE_EQ(factor_error(0.0, 0.2), 2.0);  // clamped to kMinRainForFactor
}

// A problem whose truth is known: log2(MOR) and the rain rate are linear in feature 0 plus
// Gaussian noise of known sigma, in 8 sources. The held-out offsets must come out near
// +-1.2816 sigma, the cross-conformal coverage near 0.8, the median factor near the
// median of |noise|.
TEST(Intervals, SyntheticHeadsRecoverTheNoiseQuantilesAndCoverEightyPercent) {
  std::mt19937 rng(3);
  std::normal_distribution<double> unit(0.0, 1.0);
  constexpr double kMorSigma = 0.3;   // log2 m
  constexpr double kRainSigma = 2.0;  // mm/h
  std::vector<Frame> frames;
  for (int source = 0; source < 8; ++source) {
    for (int i = 0; i < 150; ++i) {
      for (WeatherClass cls : {WeatherClass::fog, WeatherClass::rain, WeatherClass::clear}) {
        Frame f;
        f.source = "s" + std::to_string(source);
        f.split = "train";
        f.cls = cls;
        f.features.valid_mask = (std::uint64_t{1} << kFeatureCount) - 1U;
        for (std::size_t k = 0; k < kFeatureCount; ++k) f.features.value[k] = unit(rng);
        const double x = f.features.value[0];
        if (cls == WeatherClass::fog) f.mor_m = std::exp2(5.5 + 0.5 * x + kMorSigma * unit(rng));
        if (cls == WeatherClass::rain) f.rain_mm_h = 30.0 + 8.0 * x + kRainSigma * unit(rng);
        frames.push_back(f);
      }
    }
  }
  FloatModel model = standardisation_of(frames);
  fit_regression(frames, &model);
  ASSERT_TRUE(model.has_regression);
  CoverageReport mor, rain;
  fit_intervals(frames, &model, &mor, &rain);
  ASSERT_TRUE(model.has_intervals);
  EXPECT_NEAR(model.log2_mor_low, -1.2816 * kMorSigma, 0.05);
  EXPECT_NEAR(model.log2_mor_high, 1.2816 * kMorSigma, 0.05);
  EXPECT_NEAR(model.rain_low, -1.2816 * kRainSigma, 0.3);
  EXPECT_NEAR(model.rain_high, 1.2816 * kRainSigma, 0.3);
  EXPECT_EQ(mor.total.frames, 8U * 150U);
  EXPECT_NEAR(mor.total.coverage(), 0.8, 0.04);
  EXPECT_NEAR(rain.total.coverage(), 0.8, 0.04);
  EXPECT_NEAR(mor.total.median_factor_error, std::exp2(0.6745 * kMorSigma), 0.03);

  // The device carries the same offsets.
  std::uint32_t clipped = 0;
  const LinearWeatherModel device = to_device(model, &clipped);
  EXPECT_NE(device.regression_heads & kHeadIntervals, 0);
  EXPECT_TRUE(tables_in_range(device));
  QuantizedFeatures q;  // the class heads are untrained here: force fog with a bias

  quantize_features(frames[0].features, device, q, nullptr);
  LinearWeatherModel fog_only = device;
  fog_only.classes[static_cast<std::size_t>(WeatherClass::fog)].bias_q16 = 1 << 16;
  const WeatherDecision d = classify(q, fog_only);
  ASSERT_EQ(d.cls, WeatherClass::fog);
  EXPECT_NEAR(std::log2(double(d.mor_low_m) / d.mor_m), model.log2_mor_low, 0.03);
  EXPECT_NEAR(std::log2(double(d.mor_high_m) / d.mor_m), model.log2_mor_high, 0.03);
}

}  // namespace
}  // namespace lidarwx::train
