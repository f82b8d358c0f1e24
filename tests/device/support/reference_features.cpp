#include "support/reference_features.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace lidarwx::test {
namespace {

struct Sample {
  double x, y, z, r, phi, theta, intensity;
  int echo;
};

// Isolated-return counts: per echo set and laser, the ROI returns in firing order; a
// return is isolated when neither list neighbour is within 3 deg and 0.5 m of it.
void reference_isolation(const std::vector<Point>& frame_points, const RoiBox& roi,
                         ReferenceFeatures& f) {
  std::vector<Point> rows[2][32];
  for (const Point& p : frame_points) {
    if (!roi.contains(p)) {
      continue;
    }
    if ((p.echo & kEcho1) != 0) {
      rows[0][p.laser % 32].push_back(p);
    } else if (p.echo == kEcho2) {
      rows[1][p.laser % 32].push_back(p);
    }
  }
  auto neighbours = [](const Point& earlier, const Point& later) {
    const int gap = (later.azimuth_cdeg - earlier.azimuth_cdeg + 36000) % 36000;
    const double dd = std::fabs(static_cast<double>(later.distance_mm) - earlier.distance_mm);
    return gap <= 300 && dd <= 500.0;
  };
  std::array<double, 18> count{};
  for (int set = 0; set < 2; ++set) {
    for (const auto& row : rows[set]) {
      for (std::size_t i = 0; i < row.size(); ++i) {
        const bool confirmed = (i > 0 && neighbours(row[i - 1], row[i])) ||
                               (i + 1 < row.size() && neighbours(row[i], row[i + 1]));
        if (confirmed) {
          continue;
        }
        const double r = row[i].distance_mm / 1000.0;
        const int rb = r < 2.0 ? 0 : (r < 4.0 ? 1 : 2);
        const int ib = row[i].intensity == 0 ? 0 : (row[i].intensity <= 2 ? 1 : 2);
        count[static_cast<std::size_t>(set * 9 + rb * 3 + ib)] += 1.0;
      }
    }
  }
  for (std::size_t b = 0; b < count.size(); ++b) {
    f.value[kPaperFeatureCount + b] = std::sqrt(count[b]);
    f.valid[kPaperFeatureCount + b] = true;
  }
}

}  // namespace

// Version 4 from the points of the whole frame: the isolated counts over all intensities
// from the per-bin ones, range percentiles and far shares by sorting the strongest return
// of each firing (a dual last return only where its firing has no strongest), and the
// intensity reference as the median of a sorted list, interpolated in its byte's bin.
// The empty shares need the firing count, which points do not carry: the test checks them.
void reference_revolution(const std::vector<Point>& points, ReferenceFeatures& f) {
  for (std::size_t s = 0; s < kIsolationEchoSets; ++s) {
    for (std::size_t rb = 0; rb < kIsolationRangeBins; ++rb) {
      double sum = 0.0;
      for (std::size_t ib = 0; ib < kIsolationIntensityBins; ++ib) {
        const double root = f.value[kPaperFeatureCount + s * kIsolationBins +
                                    rb * kIsolationIntensityBins + ib];
        sum += root * root;
      }
      f.value[kFirstRobustFeature + s * kIsolationRangeBins + rb] = std::sqrt(std::round(sum));
      f.valid[kFirstRobustFeature + s * kIsolationRangeBins + rb] = true;
    }
  }
  std::vector<double> ranges_m;
  std::vector<int> reference;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point& p = points[i];
    bool strongest = (p.echo & kEcho1) != 0U;
    if (p.echo == kEcho2) {
      // Last only: its firing's strongest would be the point just before it (same laser
      // and azimuth, echo 1); without one it stands for the firing.
      const bool has_strongest = i > 0 && points[i - 1].echo == kEcho1 &&
                                 points[i - 1].laser == p.laser &&
                                 points[i - 1].azimuth_cdeg == p.azimuth_cdeg;
      strongest = !has_strongest;
    }
    if (!strongest) {
      continue;
    }
    ranges_m.push_back(static_cast<double>(p.distance_mm) / 1000.0);
    if (p.distance_mm >= 5000U && p.distance_mm <= 40000U) {
      reference.push_back(p.intensity);
    }
  }
  auto set = [&f](Feature feature, double v) {
    f.value[static_cast<std::size_t>(feature)] = v;
    f.valid[static_cast<std::size_t>(feature)] = true;
  };
  if (!ranges_m.empty()) {
    std::sort(ranges_m.begin(), ranges_m.end());
    const double n = static_cast<double>(ranges_m.size());
    auto percentile = [&](double q) {
      const auto rank = static_cast<std::size_t>(std::max(1.0, std::ceil(q * n)));
      return std::floor(ranges_m[rank - 1]) + 0.5;
    };
    set(Feature::range_p50, percentile(0.5));
    set(Feature::range_p90, percentile(0.9));
    double far20 = 0.0;
    double far40 = 0.0;
    for (const double r : ranges_m) {
      far20 += r >= 20.0 ? 1.0 : 0.0;
      far40 += r >= 40.0 ? 1.0 : 0.0;
    }
    set(Feature::far_share_20m, far20 / n);
    set(Feature::far_share_40m, far40 / n);
  }
  if (!reference.empty()) {
    std::sort(reference.begin(), reference.end());
    const double n = static_cast<double>(reference.size());
    // The byte v holding the middle, and the share of its count below the middle.
    const int v = reference[static_cast<std::size_t>(std::ceil(n / 2.0)) - 1];
    const double below = static_cast<double>(
        std::lower_bound(reference.begin(), reference.end(), v) - reference.begin());
    const double count = static_cast<double>(
        std::upper_bound(reference.begin(), reference.end(), v) -
        std::lower_bound(reference.begin(), reference.end(), v));
    const double median = std::max(0.25, v - 0.5 + (n / 2.0 - below) / count);
    f.value[static_cast<std::size_t>(Feature::rel_intensity)] = median;  // divided below
  }
}

ReferenceFeatures reference_features(const std::vector<Point>& frame_points, const RoiBox& roi,
                                     DualCounting counting) {
  // Expand every ROI point into the samples the paper counts.
  std::vector<Sample> samples;
  for (const Point& p : frame_points) {
    if (!roi.contains(p)) {
      continue;
    }
    // REP-103 azimuth in degrees, (-180, 180]: atan2 of the beam direction.
    double phi = -static_cast<double>(p.azimuth_cdeg) / 100.0;
    if (phi <= -180.0) {
      phi += 360.0;
    }
    Sample s{p.x_mm / 1000.0, p.y_mm / 1000.0, p.z_mm / 1000.0, p.distance_mm / 1000.0, phi,
             p.elevation_cdeg / 100.0, static_cast<double>(p.intensity), 1};
    if (p.echo == kEchoBoth) {
      samples.push_back(s);
      if (counting == DualCounting::paper) {
        s.echo = 2;
        samples.push_back(s);
      }
    } else {
      s.echo = p.echo == kEcho2 ? 2 : 1;
      samples.push_back(s);
    }
  }
  ReferenceFeatures f;
  reference_isolation(frame_points, roi, f);
  reference_revolution(frame_points, f);
  std::array<double, 3> n_echo{};
  std::array<double, 3> sum_r_echo{};
  for (const Sample& s : samples) {
    n_echo[static_cast<std::size_t>(s.echo - 1)] += 1.0;
    sum_r_echo[static_cast<std::size_t>(s.echo - 1)] += s.r;
  }
  for (std::size_t e = 0; e < 3; ++e) {
    f.value[e] = n_echo[e];
    f.valid[e] = true;
    if (n_echo[e] > 0.0) {
      f.value[3 + e] = sum_r_echo[e] / n_echo[e];
      f.valid[3 + e] = true;
    }
  }
  const double n = static_cast<double>(samples.size());
  if (samples.empty()) {
    f.value[static_cast<std::size_t>(Feature::rel_intensity)] = 0.0;  // needs an ROI sample
    return f;
  }
  auto mean_of = [&](auto get) {
    double sum = 0.0;
    for (const Sample& s : samples) sum += get(s);
    return sum / n;
  };
  auto var_of = [&](auto get) {
    const double m = mean_of(get);
    double sum = 0.0;
    for (const Sample& s : samples) sum += (get(s) - m) * (get(s) - m);
    return sum / n;
  };
  auto set = [&](std::size_t i, double v) {
    f.value[i] = v;
    f.valid[i] = true;
  };
  set(6, mean_of([](const Sample& s) { return static_cast<double>(s.echo); }));
  set(7, var_of([](const Sample& s) { return static_cast<double>(s.echo); }));
  set(8, mean_of([](const Sample& s) { return s.r; }));
  set(9, mean_of([](const Sample& s) { return s.phi; }));
  set(10, mean_of([](const Sample& s) { return s.theta; }));
  set(11, var_of([](const Sample& s) { return s.intensity; }));
  const std::size_t rel = static_cast<std::size_t>(Feature::rel_intensity);
  if (f.value[rel] > 0.0) {
    set(rel, mean_of([](const Sample& s) { return s.intensity; }) / f.value[rel]);
  }
  set(12, mean_of([](const Sample& s) { return s.intensity; }));

  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Sample& s : samples) mean += Eigen::Vector3d(s.x, s.y, s.z);
  mean /= n;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Sample& s : samples) {
    const Eigen::Vector3d d = Eigen::Vector3d(s.x, s.y, s.z) - mean;
    cov += d * d.transpose();
  }
  cov /= n;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
  const Eigen::Vector3d values = solver.eigenvalues();
  const Eigen::Matrix3d vectors = solver.eigenvectors();
  // Attach eigenvalues to axes by the permutation with the largest squared alignment.
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  int best = 0;
  double best_score = -1.0;
  for (int p = 0; p < 6; ++p) {
    double score = 0.0;
    for (int axis = 0; axis < 3; ++axis) {
      score += vectors(axis, perms[p][axis]) * vectors(axis, perms[p][axis]);
    }
    if (score > best_score + 1e-12) {
      best_score = score;
      best = p;
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    set(static_cast<std::size_t>(13 + axis), std::max(0.0, values(perms[best][axis])));
  }
  return f;
}

}  // namespace lidarwx::test
