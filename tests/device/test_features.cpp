#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <set>
#include <utility>
#include <random>

#include "lidarwx/features.hpp"
#include "lidarwx/sensor_pipeline.hpp"
#include "support/packet_builder.hpp"
#include "support/pipeline_runner.hpp"
#include "support/reference_features.hpp"

namespace lidarwx {
namespace {

using Matrix = std::array<std::array<double, 3>, 3>;

TEST(Eigen3x3, JacobiAgreesWithEigenOnRandomCovariances) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    Eigen::Matrix3d a;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) a(i, j) = normal(rng) * (trial % 3 == 0 ? 100.0 : 1.0);
    const Eigen::Matrix3d cov = a * a.transpose();
    Matrix m{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m[i][j] = cov(i, j);
    const SymmetricEigen3 ours = eigen_symmetric3(m);
    std::array<double, 3> v = ours.values;
    std::sort(v.begin(), v.end());
    const Eigen::Vector3d ref = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues();
    const double scale = ref.cwiseAbs().maxCoeff();
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(v[static_cast<std::size_t>(i)], ref(i), 1e-12 * scale) << "trial " << trial;
    }
    // Eigenvectors: A v = lambda v.
    for (std::size_t j = 0; j < 3; ++j) {
      const Eigen::Vector3d vec(ours.vectors[0][j], ours.vectors[1][j], ours.vectors[2][j]);
      EXPECT_NEAR((cov * vec - ours.values[j] * vec).norm(), 0.0, 1e-11 * scale);
      EXPECT_NEAR(vec.norm(), 1.0, 1e-12);
    }
  }
}

TEST(Eigen3x3, DegenerateMatricesAreHandled) {
  const SymmetricEigen3 zero = eigen_symmetric3(Matrix{});
  EXPECT_EQ(axis_eigenvalues(zero), (std::array<double, 3>{0.0, 0.0, 0.0}));
  const SymmetricEigen3 iso = eigen_symmetric3({{{2, 0, 0}, {0, 2, 0}, {0, 0, 2}}});
  EXPECT_EQ(axis_eigenvalues(iso), (std::array<double, 3>{2.0, 2.0, 2.0}));
  const SymmetricEigen3 diag = eigen_symmetric3({{{1, 0, 0}, {0, 5, 0}, {0, 0, 3}}});
  EXPECT_EQ(axis_eigenvalues(diag), (std::array<double, 3>{1.0, 5.0, 3.0}));
}

TEST(Eigen3x3, EigenvaluesAttachToTheAxisTheirVectorIsClosestTo) {
  // Elongated along y, slightly rotated about z: the big eigenvalue must land on y.
  const double c = std::cos(0.2);
  const double s = std::sin(0.2);
  Eigen::Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  const Eigen::Matrix3d cov = r * Eigen::Vector3d(0.5, 9.0, 0.1).asDiagonal() * r.transpose();
  Matrix m{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] = cov(i, j);
  const std::array<double, 3> axes = axis_eigenvalues(eigen_symmetric3(m));
  EXPECT_NEAR(axes[0], 0.5, 1e-12);
  EXPECT_NEAR(axes[1], 9.0, 1e-12);
  EXPECT_NEAR(axes[2], 0.1, 1e-12);
}

TEST(Features, AnEmptyRoiGivesZeroCountsAndNoOtherValidFeature) {
  const FeatureVector v = compute_features(RoiMoments{}, IsolatedReturnCounts{}, RevolutionSummary{});
  // The echo counts and the isolated-return counts (per intensity bin and over all) are
  // defined, nothing else: no firing, no return, no reference.
  const std::uint64_t isolated_bits = ((std::uint64_t{1} << 24) - 1U) << kPaperFeatureCount;
  EXPECT_EQ(v.valid_mask, 0b111U | isolated_bits);
  for (double x : v.value) {
    EXPECT_EQ(x, 0.0);
    EXPECT_FALSE(std::isnan(x));
  }
}

TEST(Features, OnlyEcho1PresentLeavesEcho2MeanUndefined) {
  RoiMoments m;
  m.count[0] = 2;
  m.sum_range_mm[0] = 6000;
  m.sum_intensity = 20;
  m.sum_intensity_sq = 200;
  const FeatureVector v = compute_features(m, IsolatedReturnCounts{}, RevolutionSummary{});
  EXPECT_TRUE(v.valid(Feature::mean_r_echo1));
  EXPECT_DOUBLE_EQ(v[Feature::mean_r_echo1], 3.0);
  EXPECT_FALSE(v.valid(Feature::mean_r_echo2));
  EXPECT_EQ(v[Feature::mean_r_echo2], 0.0);
  EXPECT_TRUE(v.valid(Feature::mean_echo));
  EXPECT_DOUBLE_EQ(v[Feature::mean_echo], 1.0);
  EXPECT_DOUBLE_EQ(v[Feature::var_echo], 0.0);
  EXPECT_DOUBLE_EQ(v[Feature::var_intensity], 0.0);
}

TEST(Features, NamesAreTheDocumentedColumnNames) {
  EXPECT_STREQ(feature_name(Feature::n_echo1), "n_echo1");
  EXPECT_STREQ(feature_name(Feature::mean_r_echo2), "mean_r_echo2");
  EXPECT_STREQ(feature_name(Feature::eig_z), "eig_z");
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    EXPECT_STRNE(feature_name(static_cast<Feature>(f)), "unknown_feature");
  }
}

// A scene with structure in the ROI: ranges and intensities vary per laser and azimuth,
// dual returns distinct for some beams and identical for others.
test::GroupFiller varied_scene(vlp16::ReturnMode mode) {
  return [mode](test::Packet& p, std::size_t group, std::uint16_t az) {
    for (std::size_t k = 0; k < vlp16::kRecordsPerBlock; ++k) {
      const auto laser = static_cast<std::uint16_t>(k % 16);
      const auto d = static_cast<std::uint16_t>(1500 + 300 * laser + (az % 997));
      const vlp16::Echo strongest{d, static_cast<std::uint8_t>(10 + (az + 7 * k) % 90)};
      if (mode == vlp16::ReturnMode::dual) {
        const bool identical = (az / 40 + k) % 3 == 0;
        const vlp16::Echo last{identical ? d : static_cast<std::uint16_t>(d + 900 + 11 * k),
                               static_cast<std::uint8_t>(5 + k)};
        vlp16::set_dual_pair(p.data(), group, k, strongest, identical ? strongest : last);
      } else {
        vlp16::set_single_return(p.data(), group, k, strongest);
      }
    }
  };
}

void expect_matches_reference(const test::RunOutput& out, const PipelineConfig& config) {
  ASSERT_EQ(out.frames.size(), out.frame_points.size());
  int checked = 0;
  for (std::size_t f = 0; f < out.frames.size(); ++f) {
    const test::ReferenceFeatures ref =
        test::reference_features(out.frame_points[f], config.roi, config.dual_counting);
    const FeatureVector& got = out.frames[f].features;
    // The empty shares need the firing count, which points do not carry: check the firings
    // with a return per band against the points instead, and the share from them.
    const RevolutionSummary& revolution = out.frames[f].revolution;
    std::array<std::set<std::pair<std::uint16_t, std::uint8_t>>, kElevationBands> fired;
    for (const Point& p : out.frame_points[f]) {
      const std::size_t band = p.elevation_cdeg < -800 ? 0U
                               : p.elevation_cdeg < 0  ? 1U
                               : p.elevation_cdeg < 800 ? 2U
                                                        : 3U;
      fired[band].insert({p.azimuth_cdeg, p.laser});  // one firing: its laser and azimuth
    }
    for (std::size_t b = 0; b < kElevationBands; ++b) {
      const auto feature = static_cast<Feature>(static_cast<std::size_t>(Feature::empty_band0) + b);
      ASSERT_EQ(got.valid(feature), revolution.firings[b] > 0U) << "frame " << f << " band " << b;
      if (revolution.firings[b] == 0U) {
        continue;
      }
      ASSERT_EQ(revolution.firings[b] - revolution.empty[b], fired[b].size())
          << "frame " << f << " band " << b;
      EXPECT_EQ(got[feature], static_cast<double>(revolution.empty[b]) /
                                  static_cast<double>(revolution.firings[b]));
    }
    for (std::size_t i = 0; i < kFeatureCount; ++i) {
      if (i >= static_cast<std::size_t>(Feature::empty_band0) &&
          i < static_cast<std::size_t>(Feature::empty_band0) + kElevationBands) {
        continue;  // checked above
      }
      ASSERT_EQ(got.valid(static_cast<Feature>(i)), ref.valid[i]) << "frame " << f << " f" << i;
      // Stated tolerance: 1e-9 relative (plus 1e-9 absolute). The library sums integers
      // exactly and the reference does two-pass doubles on the same mm-rounded points.
      EXPECT_NEAR(got.value[i], ref.value[i], 1e-9 + 1e-9 * std::fabs(ref.value[i]))
          << "frame " << f << " " << feature_name(static_cast<Feature>(i));
    }
    if (ref.value[0] > 0.0) {
      ++checked;
    }
  }
  EXPECT_GE(checked, 2);
}

TEST(Features, StreamingMomentsMatchADoublePrecisionComputationFromThePoints) {
  for (const auto mode : {vlp16::ReturnMode::strongest, vlp16::ReturnMode::dual}) {
    for (const auto counting : {DualCounting::paper, DualCounting::distinct}) {
      PipelineConfig config;
      config.dual_counting = counting;
      static SensorPipeline pipeline;
      ASSERT_EQ(pipeline.configure(config), Status::ok);
      test::StreamSpec spec;
      spec.mode = mode;
      const auto out =
          test::run_packets(pipeline, test::make_stream(spec, 500, varied_scene(mode)), true);
      expect_matches_reference(out, config);
    }
  }
}

TEST(Features, RealRecordingsMatchTheDoublePrecisionComputation) {
  for (const char* name : {"einride_strongest_400pkts.bin", "rustlidar_strongest_2018.pcap",
                           "veloview_strongest_20hz_first400.pcap"}) {
    PipelineConfig config;
    // A wider ROI so that the indoor scenes put thousands of points into it.
    config.roi.x_min_mm = -20000;
    config.roi.y_min_mm = -20000;
    config.roi.y_max_mm = 20000;
    static SensorPipeline pipeline;
    ASSERT_EQ(pipeline.configure(config), Status::ok);
    SCOPED_TRACE(name);
    expect_matches_reference(test::run_recording(pipeline, name, true), config);
  }
}

TEST(Features, PaperCountingWeighsIdenticalPairsTwiceDistinctOnce) {
  test::StreamSpec spec;
  spec.mode = vlp16::ReturnMode::dual;
  const auto packets = test::make_stream(
      spec, 200, test::uniform_filler(spec.mode, {3000, 40}, {3000, 40}));  // all identical
  PipelineConfig config;
  static SensorPipeline pipeline;
  ASSERT_EQ(pipeline.configure(config), Status::ok);
  const auto paper = test::run_packets(pipeline, packets);
  config.dual_counting = DualCounting::distinct;
  ASSERT_EQ(pipeline.configure(config), Status::ok);
  const auto distinct = test::run_packets(pipeline, packets);
  const FeatureVector& a = paper.frames[1].features;
  const FeatureVector& b = distinct.frames[1].features;
  EXPECT_GT(a[Feature::n_echo1], 0.0);
  EXPECT_EQ(a[Feature::n_echo1], a[Feature::n_echo2]);
  EXPECT_DOUBLE_EQ(a[Feature::mean_echo], 1.5);
  EXPECT_DOUBLE_EQ(a[Feature::var_echo], 0.25);
  EXPECT_EQ(b[Feature::n_echo1], a[Feature::n_echo1]);
  EXPECT_EQ(b[Feature::n_echo2], 0.0);
  EXPECT_FALSE(b.valid(Feature::mean_r_echo2));
  EXPECT_DOUBLE_EQ(b[Feature::mean_echo], 1.0);
  EXPECT_DOUBLE_EQ(a[Feature::mean_r], b[Feature::mean_r]);  // same points, other weights
}

}  // namespace
}  // namespace lidarwx
