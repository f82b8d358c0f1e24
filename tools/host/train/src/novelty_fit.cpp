// Fits the novelty tables (novelty_detector.hpp) and calibrates their threshold on
// out-of-fold distances: a held-out source's frames against Gaussians fitted without it.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "lidarwx/train/training.hpp"

namespace lidarwx::train {
namespace {

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

/// Per-class sums of the used features' z: enough to get a mean and a covariance.
struct Moments {
  std::array<double, kClassCount> n{};
  std::array<Vector, kClassCount> sum;
  std::array<Matrix, kClassCount> outer;
  explicit Moments(Eigen::Index dims) {
    for (std::size_t c = 0; c < kClassCount; ++c) {
      sum[c] = Vector::Zero(dims);
      outer[c] = Matrix::Zero(dims, dims);
    }
  }
  void add(std::size_t c, const Vector& z, double sign) {
    n[c] += sign;
    sum[c] += sign * z;
    outer[c] += sign * z * z.transpose();
  }
};

/// One class's Gaussian in the used dimensions: mean and W = chol(Sigma shrunk)^-1.
struct Gaussian {
  Vector mean;
  Matrix whiten;
};

Gaussian gaussian_of(const Moments& m, std::size_t c, const NoveltyOptions& options) {
  const Eigen::Index dims = m.sum[c].size();
  Gaussian g;
  if (m.n[c] < 2.0) {  // a class without frames: a unit Gaussian at the origin
    g.mean = Vector::Zero(dims);
    g.whiten = Matrix::Identity(dims, dims);
    return g;
  }
  g.mean = m.sum[c] / m.n[c];
  Matrix cov = (m.outer[c] - m.n[c] * g.mean * g.mean.transpose()) / (m.n[c] - 1.0);
  // Shrinkage towards the diagonal and a ridge: a few thousand frames of correlated counts
  // give a near-singular covariance; unseen scenes vary along its thin directions.
  const Matrix diagonal = cov.diagonal().asDiagonal();
  cov = (1.0 - options.diagonal_shrinkage) * cov + options.diagonal_shrinkage * diagonal;
  cov.diagonal().array() += options.ridge;
  const Matrix lower = cov.llt().matrixL();
  g.whiten = lower.triangularView<Eigen::Lower>().solve(Matrix::Identity(dims, dims));
  return g;
}

double min_distance(const std::array<Gaussian, kClassCount>& gaussians, const Vector& z) {
  double best = INFINITY;
  for (const Gaussian& g : gaussians) {
    best = std::min(best, (g.whiten.triangularView<Eigen::Lower>() * (z - g.mean)).squaredNorm());
  }
  return best;
}

}  // namespace

std::array<std::int32_t, kFeatureCount> device_z(const LinearWeatherModel& model,
                                                  const FeatureVector& features) {
  QuantizedFeatures q;
  quantize_features(features, model, q, nullptr);
  std::array<std::int32_t, kFeatureCount> z{};
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    z[f] = standardize(q.x_q[f], model.scaling[f], nullptr);
  }
  return z;
}

NoveltyReport fit_novelty(const std::vector<Frame>& frames, LinearWeatherModel* model,
                          const NoveltyOptions& options) {
  NoveltyReport report;
  // Only the features the class scores use: a feature the classifier ignores may differ
  // between sensors without making the decision less sound.
  std::vector<std::size_t> used;
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    bool any = false;
    for (const LinearHead& h : model->classes) any = any || h.weight_q16[f] != 0;
    if (any) used.push_back(f);
  }
  report.used_features = used.size();
  NoveltyModel& n = model->novelty;
  n = NoveltyModel{};
  n.z_min_q16.fill(-kZLimitQ16);
  n.z_max_q16.fill(kZLimitQ16);
  if (used.empty() || frames.empty()) {
    return report;  // threshold 0: the check is off
  }
  const auto dims = static_cast<Eigen::Index>(used.size());
  std::vector<Vector> z(frames.size(), Vector(dims));
  std::vector<std::int32_t> lo(used.size(), INT32_MAX);
  std::vector<std::int32_t> hi(used.size(), INT32_MIN);
  Moments all(dims);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::array<std::int32_t, kFeatureCount> zq = device_z(*model, frames[i].features);
    for (std::size_t k = 0; k < used.size(); ++k) {
      z[i][static_cast<Eigen::Index>(k)] = std::ldexp(static_cast<double>(zq[used[k]]), -kZFracBits);
      lo[k] = std::min(lo[k], zq[used[k]]);
      hi[k] = std::max(hi[k], zq[used[k]]);
    }
    all.add(static_cast<std::size_t>(frames[i].cls), z[i], 1.0);
  }
  // Out-of-fold distances, one fold per source.
  std::vector<double> oof;
  oof.reserve(frames.size());
  for (const Fold& fold : source_folds(frames)) {
    Moments without = all;
    for (const std::size_t i : fold.validation) {
      without.add(static_cast<std::size_t>(frames[i].cls), z[i], -1.0);
    }
    std::array<Gaussian, kClassCount> g;
    for (std::size_t c = 0; c < kClassCount; ++c) g[c] = gaussian_of(without, c, options);
    for (const std::size_t i : fold.validation) oof.push_back(min_distance(g, z[i]));
  }
  report.oof_quantile = quantile(oof, options.quantile);
  report.oof_max = *std::max_element(oof.begin(), oof.end());
  report.threshold = report.oof_quantile * options.margin;
  // The final tables from every frame.
  for (std::size_t c = 0; c < kClassCount; ++c) {
    const Gaussian g = gaussian_of(all, c, options);
    NoveltyGaussian& out = n.classes[c];
    for (std::size_t a = 0; a < used.size(); ++a) {
      const auto ia = static_cast<Eigen::Index>(a);
      out.mean_q16[used[a]] = std::clamp(quantize_weight(g.mean[ia], kZFracBits, &report.clipped),
                                         -kNoveltyMeanLimitQ16, kNoveltyMeanLimitQ16);
      for (std::size_t b = 0; b <= a; ++b) {
        out.whiten_q16[novelty_triangle_index(used[a], used[b])] =
            quantize_weight(g.whiten(ia, static_cast<Eigen::Index>(b)), kWeightFracBits, &report.clipped);
      }
    }
  }
  for (std::size_t k = 0; k < used.size(); ++k) {
    const double span = std::ldexp(static_cast<double>(hi[k]) - lo[k], -kZFracBits);
    const double widen = options.range_margin_fraction * span + options.range_margin_z;
    n.z_min_q16[used[k]] = quantize_weight(std::ldexp(lo[k], -kZFracBits) - widen, kZFracBits, nullptr);
    n.z_max_q16[used[k]] = quantize_weight(std::ldexp(hi[k], -kZFracBits) + widen, kZFracBits, nullptr);
  }
  n.distance_threshold_q16 =
      std::max(1, quantize_weight(std::min(report.threshold, 32767.0), kZFracBits, &report.clipped));
  std::size_t above = 0;
  for (const double d : oof) above += d > report.threshold ? 1U : 0U;
  report.oof_above_threshold = above;
  report.oof_frames = oof.size();
  return report;
}

}  // namespace lidarwx::train
