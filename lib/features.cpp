#include "lidarwx/features.hpp"

#include <cmath>

namespace lidarwx {
namespace {

constexpr std::uint64_t bit(Feature f) { return std::uint64_t{1} << static_cast<unsigned>(f); }

void set(FeatureVector& v, Feature f, double value) {
  v.value[static_cast<std::size_t>(f)] = value;
  v.valid_mask |= bit(f);
}

// One Jacobi rotation that zeroes a[p][q] (Numerical Recipes' stable form).
void rotate(std::array<std::array<double, 3>, 3>& a, std::array<std::array<double, 3>, 3>& v,
            std::size_t p, std::size_t q) {
  const double apq = a[p][q];
  const double g = 100.0 * std::fabs(apq);
  if (apq == 0.0) {
    return;
  }
  if (std::fabs(a[p][p]) + g == std::fabs(a[p][p]) &&
      std::fabs(a[q][q]) + g == std::fabs(a[q][q])) {
    a[p][q] = 0.0;
    a[q][p] = 0.0;
    return;
  }
  const double theta = (a[q][q] - a[p][p]) / (2.0 * apq);
  double t = 0.0;
  if (std::fabs(theta) > 1e150) {
    t = 0.5 / theta;
  } else {
    t = 1.0 / (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
    if (theta < 0.0) {
      t = -t;
    }
  }
  const double c = 1.0 / std::sqrt(t * t + 1.0);
  const double s = t * c;
  for (std::size_t k = 0; k < 3; ++k) {
    const double akp = a[k][p];
    const double akq = a[k][q];
    a[k][p] = c * akp - s * akq;
    a[k][q] = s * akp + c * akq;
  }
  for (std::size_t k = 0; k < 3; ++k) {
    const double apk = a[p][k];
    const double aqk = a[q][k];
    a[p][k] = c * apk - s * aqk;
    a[q][k] = s * apk + c * aqk;
  }
  a[p][q] = 0.0;
  a[q][p] = 0.0;
  for (std::size_t k = 0; k < 3; ++k) {
    const double vkp = v[k][p];
    const double vkq = v[k][q];
    v[k][p] = c * vkp - s * vkq;
    v[k][q] = s * vkp + c * vkq;
  }
}

double share(std::uint32_t part, std::uint32_t whole) {
  return static_cast<double>(part) / static_cast<double>(whole);
}

// Version 4: the isolated counts over all intensities, then the whole-revolution features.
// rel_intensity is set by compute_features (it needs the ROI moments).
void add_revolution_features(FeatureVector& v, const IsolatedReturnCounts& isolated,
                             const RevolutionSummary& r) {
  for (std::size_t s = 0; s < kIsolationEchoSets; ++s) {
    for (std::size_t rb = 0; rb < kIsolationRangeBins; ++rb) {
      std::uint32_t sum = 0;
      for (std::size_t ib = 0; ib < kIsolationIntensityBins; ++ib) {
        sum += isolated.count[s][rb * kIsolationIntensityBins + ib];
      }
      set(v, static_cast<Feature>(kFirstRobustFeature + s * kIsolationRangeBins + rb),
          std::sqrt(static_cast<double>(sum)));
    }
  }
  for (std::size_t b = 0; b < kElevationBands; ++b) {
    if (r.firings[b] > 0U) {
      set(v, static_cast<Feature>(static_cast<std::size_t>(Feature::empty_band0) + b),
          share(r.empty[b], r.firings[b]));
    }
  }
  if (r.returns > 0U) {
    // Bin centres: the bins are 1 m wide from 0 m.
    set(v, Feature::range_p50, static_cast<double>(r.range_p50_bin) + 0.5);
    set(v, Feature::range_p90, static_cast<double>(r.range_p90_bin) + 0.5);
    set(v, Feature::far_share_20m, share(r.far[0], r.returns));
    set(v, Feature::far_share_40m, share(r.far[1], r.returns));
  }
}

// A reference below a quarter of an intensity step (a sensor that reports 0 for nearly
// everything) is held there, so the ratio stays finite and a gain change still scales both.
constexpr double kMinReference = 0.25;

// The median intensity of the reference returns, interpolated inside its byte's bin:
// v - 0.5 + (n / 2 - below) / at = v + (n - 2 below - at) / (2 at), from exact integers.
double reference_median(const RevolutionSummary& r) {
  const double numerator =
      static_cast<double>(std::int64_t{r.reference_returns} - 2 * std::int64_t{r.reference_below} -
                          std::int64_t{r.reference_at});
  const double median = static_cast<double>(r.reference_median_byte) +
                        numerator / (2.0 * static_cast<double>(r.reference_at));
  return median > kMinReference ? median : kMinReference;
}

}  // namespace

SymmetricEigen3 eigen_symmetric3(const std::array<std::array<double, 3>, 3>& matrix) {
  std::array<std::array<double, 3>, 3> a = matrix;
  std::array<std::array<double, 3>, 3> v{{{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}}};
  constexpr int kMaxSweeps = 12;
  for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
    if (a[0][1] == 0.0 && a[0][2] == 0.0 && a[1][2] == 0.0) {
      break;
    }
    rotate(a, v, 0, 1);
    rotate(a, v, 0, 2);
    rotate(a, v, 1, 2);
  }
  SymmetricEigen3 out{};
  out.values = {a[0][0], a[1][1], a[2][2]};
  out.vectors = v;
  return out;
}

std::array<double, 3> axis_eigenvalues(const SymmetricEigen3& eigen) {
  // perm[axis] = index of the eigenpair attached to that axis.
  constexpr std::size_t kPerms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                        {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  std::size_t best = 0;
  double best_score = -1.0;
  for (std::size_t p = 0; p < 6; ++p) {
    double score = 0.0;
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const double c = eigen.vectors[axis][kPerms[p][axis]];
      score += c * c;
    }
    if (score > best_score) {
      best_score = score;
      best = p;
    }
  }
  std::array<double, 3> out{};
  for (std::size_t axis = 0; axis < 3; ++axis) {
    const double value = eigen.values[kPerms[best][axis]];
    out[axis] = value > 0.0 ? value : 0.0;  // a covariance is PSD: clamp rounding noise
  }
  return out;
}

void compute_features(const RoiMoments& m, const IsolatedReturnCounts& isolated,
                      const RevolutionSummary& revolution, FeatureVector& out) {
  FeatureVector& v = out;
  v = {};
  add_revolution_features(v, isolated, revolution);
  // Square roots: the counts are Poisson-like, and a linear model separates their roots
  // better (their variance no longer grows with the rate). sqrt is correctly rounded.
  for (std::size_t s = 0; s < kIsolationEchoSets; ++s) {
    for (std::size_t b = 0; b < kIsolationBins; ++b) {
      set(v, static_cast<Feature>(kPaperFeatureCount + s * kIsolationBins + b),
          std::sqrt(static_cast<double>(isolated.count[s][b])));
    }
  }
  set(v, Feature::n_echo1, static_cast<double>(m.count[0]));
  set(v, Feature::n_echo2, static_cast<double>(m.count[1]));
  set(v, Feature::n_echo3, static_cast<double>(m.count[2]));
  constexpr Feature kMeanRange[3] = {Feature::mean_r_echo1, Feature::mean_r_echo2,
                                     Feature::mean_r_echo3};
  for (std::size_t e = 0; e < 3; ++e) {
    if (m.count[e] > 0U) {
      set(v, kMeanRange[e],
          static_cast<double>(m.sum_range_mm[e]) / (1000.0 * static_cast<double>(m.count[e])));
    }
  }
  const std::uint64_t n = m.samples();
  if (n == 0U) {
    return;
  }
  const double nd = static_cast<double>(n);
  // Echo number moments follow from the counts; n * sum(e^2) < 2^42, exact in int64.
  const std::int64_t sum_e =
      std::int64_t{m.count[0]} + 2 * std::int64_t{m.count[1]} + 3 * std::int64_t{m.count[2]};
  const std::int64_t sum_e2 =
      std::int64_t{m.count[0]} + 4 * std::int64_t{m.count[1]} + 9 * std::int64_t{m.count[2]};
  const std::int64_t ni = static_cast<std::int64_t>(n);
  set(v, Feature::mean_echo, static_cast<double>(sum_e) / nd);
  set(v, Feature::var_echo, static_cast<double>(ni * sum_e2 - sum_e * sum_e) / (nd * nd));
  const std::uint64_t sum_r = m.sum_range_mm[0] + m.sum_range_mm[1] + m.sum_range_mm[2];
  set(v, Feature::mean_r, static_cast<double>(sum_r) / (1000.0 * nd));
  set(v, Feature::mean_phi, static_cast<double>(m.sum_phi_cdeg) / (100.0 * nd));
  set(v, Feature::mean_theta, static_cast<double>(m.sum_theta_cdeg) / (100.0 * nd));
  // n * sum(i^2) < 2^19 * 2^19 * 2^16 = 2^54: exact in int64.
  const std::int64_t si = static_cast<std::int64_t>(m.sum_intensity);
  const std::int64_t si2 = static_cast<std::int64_t>(m.sum_intensity_sq);
  set(v, Feature::var_intensity, static_cast<double>(ni * si2 - si * si) / (nd * nd));
  set(v, Feature::mean_intensity, static_cast<double>(si) / nd);
  if (revolution.reference_returns > 0U) {
    set(v, Feature::rel_intensity, static_cast<double>(si) / nd / reference_median(revolution));
  }

  // Covariance in m^2. The raw sums are below 2^53, so their conversion is exact.
  const double sx = static_cast<double>(m.sum_x);
  const double sy = static_cast<double>(m.sum_y);
  const double sz = static_cast<double>(m.sum_z);
  const double scale = 1e-6 / nd;
  const double cxx = (static_cast<double>(m.sum_xx) - sx * (sx / nd)) * scale;
  const double cyy = (static_cast<double>(m.sum_yy) - sy * (sy / nd)) * scale;
  const double czz = (static_cast<double>(m.sum_zz) - sz * (sz / nd)) * scale;
  const double cxy = (static_cast<double>(m.sum_xy) - sx * (sy / nd)) * scale;
  const double cxz = (static_cast<double>(m.sum_xz) - sx * (sz / nd)) * scale;
  const double cyz = (static_cast<double>(m.sum_yz) - sy * (sz / nd)) * scale;
  const SymmetricEigen3 eigen =
      eigen_symmetric3({{{cxx, cxy, cxz}, {cxy, cyy, cyz}, {cxz, cyz, czz}}});
  const std::array<double, 3> axes = axis_eigenvalues(eigen);
  set(v, Feature::eig_x, axes[0]);
  set(v, Feature::eig_y, axes[1]);
  set(v, Feature::eig_z, axes[2]);
}

}  // namespace lidarwx
