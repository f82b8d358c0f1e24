// The paper's 16 per-frame features (Heinzler et al. 2019, table I), computed at frame
// end from RoiMoments. Definitions and units: docs/features.md.
//
// Arithmetic: integer moments, then IEEE-754 binary64 +, -, *, / and sqrt only (no libm
// transcendental, no FMA contraction: the build passes -ffp-contract=off), so a feature
// vector is bit-identical on every target with IEEE doubles.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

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
};

inline constexpr std::size_t kFeatureCount = 16;

/// Column name of a feature, e.g. "mean_r_echo1". Never null.
const char* feature_name(Feature feature);
/// Version of the feature definitions; models record the version they were trained on.
inline constexpr std::uint16_t kFeatureDefinitionVersion = 1;

struct FeatureVector {
  std::array<double, kFeatureCount> value{};  ///< 0.0 where not valid, never NaN
  std::uint16_t valid_mask = 0;               ///< bit f set when feature f is defined

  double operator[](Feature f) const { return value[static_cast<std::size_t>(f)]; }
  bool valid(Feature f) const {
    return (valid_mask & (1U << static_cast<unsigned>(f))) != 0U;
  }
};

/// Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations (at most
/// 12 sweeps; converges quadratically, usually in 4). Only +, -, *, /, sqrt.
struct SymmetricEigen3 {
  std::array<double, 3> values{};                    ///< unsorted
  std::array<std::array<double, 3>, 3> vectors{};    ///< column j is the vector of values[j]
};
SymmetricEigen3 eigen_symmetric3(const std::array<std::array<double, 3>, 3>& matrix);

/// Eigenvalues attached to the x, y, z axes: the assignment of eigenvectors to axes that
/// maximises the sum of squared matching components; ties go to the earliest permutation
/// in the order xyz, xzy, yxz, yzx, zxy, zyx (so an isotropic matrix maps identically).
std::array<double, 3> axis_eigenvalues(const SymmetricEigen3& eigen);

/// Features of one frame. Empty sets give value 0 and a cleared valid bit:
/// mean_r_echoK needs NK > 0; features 7..16 need at least one sample.
/// Time: O(1) (Jacobi bounded). Memory: stack only.
FeatureVector compute_features(const RoiMoments& moments);

}  // namespace lidarwx
