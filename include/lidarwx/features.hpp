// The per-frame features, computed at frame end: the paper's 16 (Heinzler et al. 2019,
// table I) from RoiMoments, then 18 counts of isolated returns (isolated_returns.hpp) per
// echo set, range bin and intensity bin, as square roots. Definitions and units:
// docs/features.md.
//
// Arithmetic: integer moments, then IEEE-754 binary64 +, -, *, / and sqrt only (no libm
// transcendental, no FMA contraction: the build passes -ffp-contract=off), so a feature
// vector is bit-identical on every target with IEEE doubles.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "lidarwx/isolated_returns.hpp"
#include "lidarwx/revolution_returns.hpp"
#include "lidarwx/roi.hpp"

namespace lidarwx {

enum class Feature : std::uint8_t {
  n_echo1 = 0,     ///< N1: echo-1 returns
  n_echo2,         ///< N2: echo-2 returns
  n_echo3,         ///< N3: echo-3 returns (always 0 on the VLP-16)
  mean_r_echo1,    ///< m
  mean_r_echo2,    ///< m
  mean_r_echo3,    ///< m
  mean_echo,       ///< mean echo number e
  var_echo,        ///< population variance of e
  mean_r,          ///< m, over all samples
  mean_phi,        ///< deg, REP-103 azimuth atan2(y, x) of the beam
  mean_theta,      ///< deg, beam elevation
  var_intensity,   ///< population variance of the intensity byte
  mean_intensity,  ///< mean of the intensity byte
  eig_x,           ///< m^2, covariance eigenvalue attached to x
  eig_y,           ///< m^2, attached to y
  eig_z,           ///< m^2, attached to z
  iso1_r0_i0,      ///< sqrt(count): isolated strongest returns, < 2 m, intensity 0
  iso1_r0_i1,      ///< sqrt(count): isolated strongest returns, < 2 m, intensity 1..2
  iso1_r0_i2,      ///< sqrt(count): isolated strongest returns, < 2 m, intensity >= 3
  iso1_r1_i0,      ///< sqrt(count): isolated strongest returns, 2..4 m, intensity 0
  iso1_r1_i1,      ///< sqrt(count): isolated strongest returns, 2..4 m, intensity 1..2
  iso1_r1_i2,      ///< sqrt(count): isolated strongest returns, 2..4 m, intensity >= 3
  iso1_r2_i0,      ///< sqrt(count): isolated strongest returns, >= 4 m, intensity 0
  iso1_r2_i1,      ///< sqrt(count): isolated strongest returns, >= 4 m, intensity 1..2
  iso1_r2_i2,      ///< sqrt(count): isolated strongest returns, >= 4 m, intensity >= 3
  iso2_r0_i0,      ///< sqrt(count): isolated differing last returns (dual), < 2 m, intensity 0
  iso2_r0_i1,      ///< sqrt(count): isolated differing last returns (dual), < 2 m, intensity 1..2
  iso2_r0_i2,      ///< sqrt(count): isolated differing last returns (dual), < 2 m, intensity >= 3
  iso2_r1_i0,      ///< sqrt(count): isolated differing last returns (dual), 2..4 m, intensity 0
  iso2_r1_i1,      ///< sqrt(count): isolated differing last returns (dual), 2..4 m, intensity 1..2
  iso2_r1_i2,      ///< sqrt(count): isolated differing last returns (dual), 2..4 m, intensity >= 3
  iso2_r2_i0,      ///< sqrt(count): isolated differing last returns (dual), >= 4 m, intensity 0
  iso2_r2_i1,      ///< sqrt(count): isolated differing last returns (dual), >= 4 m, intensity 1..2
  iso2_r2_i2,      ///< sqrt(count): isolated differing last returns (dual), >= 4 m, intensity >= 3
  // Version 4: evidence that does not rest on one sensor's intensity calibration.
  iso1_r0,        ///< sqrt(count): isolated strongest returns < 2 m, any intensity
  iso1_r1,        ///< sqrt(count): isolated strongest returns 2..4 m, any intensity
  iso1_r2,        ///< sqrt(count): isolated strongest returns >= 4 m, any intensity
  iso2_r0,        ///< sqrt(count): isolated differing last returns < 2 m, any intensity
  iso2_r1,        ///< sqrt(count): isolated differing last returns 2..4 m, any intensity
  iso2_r2,        ///< sqrt(count): isolated differing last returns >= 4 m, any intensity
  empty_band0,    ///< share of the revolution's firings without a return, elevation < -8 deg
  empty_band1,    ///< the same, -8..0 deg
  empty_band2,    ///< the same, 0..8 deg
  empty_band3,    ///< the same, >= 8 deg
  range_p50,      ///< m, median beam range of the revolution's strongest returns (1 m bins)
  range_p90,      ///< m, 90th percentile of it
  far_share_20m,  ///< share of the revolution's strongest returns at >= 20 m
  far_share_40m,  ///< share at >= 40 m
  rel_intensity,  ///< ROI mean intensity / the revolution's median intensity at 5..40 m
};

/// The paper's features come first; the isolated-return counts follow in
/// IsolatedReturnCounts order (set, then range bin, then intensity bin); then (version 4)
/// the counts per set and range bin over all intensities, the whole-revolution features
/// (revolution_returns.hpp) and the relative intensity.
inline constexpr std::size_t kPaperFeatureCount = 16;
inline constexpr std::size_t kIsolatedFeatureCount = kIsolationEchoSets * kIsolationBins;
inline constexpr std::size_t kIsolatedAnyIntensityCount = kIsolationEchoSets * kIsolationRangeBins;
inline constexpr std::size_t kFirstRobustFeature = kPaperFeatureCount + kIsolatedFeatureCount;
inline constexpr std::size_t kFeatureCount = static_cast<std::size_t>(Feature::rel_intensity) + 1U;
static_assert(static_cast<std::size_t>(Feature::iso1_r0) == kFirstRobustFeature, "order");
static_assert(static_cast<std::size_t>(Feature::empty_band0) ==
                  kFirstRobustFeature + kIsolatedAnyIntensityCount,
              "order");
static_assert(kFeatureCount <= 64, "valid_mask has 64 bits");

/// Column name of a feature, e.g. "mean_r_echo1". Never null.
const char* feature_name(Feature feature);
/// Version of the feature definitions; models record the version they were trained on.
/// 1: the paper's 16 features; 2: plus the 18 isolated-return counts; 3: the counts with
/// the 3-degree neighbour gap (a dropped firing no longer isolates a surface return);
/// 4: plus the isolated counts over all intensities, the whole-revolution attenuation
/// features and the relative intensity (49 features).
inline constexpr std::uint16_t kFeatureDefinitionVersion = 4;

struct FeatureVector {
  std::array<double, kFeatureCount> value{};  ///< 0.0 where not valid, never NaN
  std::uint64_t valid_mask = 0;               ///< bit f set when feature f is defined

  double operator[](Feature f) const { return value[static_cast<std::size_t>(f)]; }
  bool valid(Feature f) const {
    return (valid_mask & (std::uint64_t{1} << static_cast<unsigned>(f))) != 0U;
  }
};

/// Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations (at most
/// 12 sweeps; converges quadratically, usually in 4). Only +, -, *, /, sqrt.
struct SymmetricEigen3 {
  std::array<double, 3> values{};                  ///< unsorted
  std::array<std::array<double, 3>, 3> vectors{};  ///< column j is the vector of values[j]
};
SymmetricEigen3 eigen_symmetric3(const std::array<std::array<double, 3>, 3>& matrix);

/// Eigenvalues attached to the x, y, z axes: the assignment of eigenvectors to axes that
/// maximises the sum of squared matching components; ties go to the earliest permutation
/// in the order xyz, xzy, yxz, yzx, zxy, zyx (so an isotropic matrix maps identically).
std::array<double, 3> axis_eigenvalues(const SymmetricEigen3& eigen);

/// Features of one frame. Empty sets give value 0 and a cleared valid bit:
/// mean_r_echoK needs NK > 0; features 7..16 need at least one sample; the isolated-return
/// counts are always valid; the shares need firings in their band, the range features a
/// return, rel_intensity an ROI sample and a reference return. Time: O(1) (Jacobi
/// bounded). Memory: stack only; the vector is written in place (no 400-byte temporary on
/// the device's stack).
void compute_features(const RoiMoments& moments, const IsolatedReturnCounts& isolated,
                      const RevolutionSummary& revolution, FeatureVector& out);

/// The same, returned by value (host code and tests).
inline FeatureVector compute_features(const RoiMoments& moments,
                                      const IsolatedReturnCounts& isolated,
                                      const RevolutionSummary& revolution) {
  FeatureVector v;
  compute_features(moments, isolated, revolution, v);
  return v;
}

}  // namespace lidarwx
