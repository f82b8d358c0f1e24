// The features computed the obvious way, in double precision, from a list of points
// (two-pass means and variances, Eigen's SelfAdjointEigenSolver for the covariance; the
// isolated returns by looking at each return's neighbours in per-laser lists).
#pragma once

#include <array>
#include <vector>

#include "lidarwx/features.hpp"
#include "lidarwx/point.hpp"
#include "lidarwx/roi.hpp"

namespace lidarwx::test {

struct ReferenceFeatures {
  std::array<double, kFeatureCount> value{};
  std::array<bool, kFeatureCount> valid{};
};

/// Features of the ROI points of one frame, given as decoded Points (all points of the
/// frame: the ROI test is applied here). Identical dual pairs count as the given mode says.
ReferenceFeatures reference_features(const std::vector<Point>& frame_points, const RoiBox& roi,
                                     DualCounting counting);

}  // namespace lidarwx::test
