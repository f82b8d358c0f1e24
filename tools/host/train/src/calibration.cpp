// Confidence calibration: one temperature for the softmax of the class margins, fitted by
// maximum likelihood on out-of-fold margins, and the expected calibration error.
#include <algorithm>
#include <cmath>

#include "lidarwx/train/training.hpp"

namespace lidarwx::train {
namespace {

std::array<double, kClassCount> softmax(const std::array<double, kClassCount>& m, double t) {
  const double top = *std::max_element(m.begin(), m.end());
  std::array<double, kClassCount> p{};
  double sum = 0.0;
  for (std::size_t c = 0; c < kClassCount; ++c) {
    p[c] = std::exp((m[c] - top) / t);
    sum += p[c];
  }
  for (double& v : p) {
    v /= sum;
  }
  return p;
}

double negative_log_likelihood(const std::vector<std::array<double, kClassCount>>& margins,
                               const std::vector<WeatherClass>& truth, double t) {
  double nll = 0.0;
  for (std::size_t i = 0; i < margins.size(); ++i) {
    const double p = softmax(margins[i], t)[static_cast<std::size_t>(truth[i])];
    nll -= std::log(std::max(p, 1e-300));
  }
  return nll;
}

}  // namespace

std::array<double, kClassCount> probabilities(const FloatModel& model, const FeatureVector& x) {
  return softmax(margins(model, x), model.temperature);
}

double fit_temperature(const std::vector<std::array<double, kClassCount>>& margins,
                       const std::vector<WeatherClass>& truth) {
  if (margins.empty()) {
    return 1.0;
  }
  // The likelihood is unimodal in log T for a fixed set of margins.
  double lo = std::log(1.0 / 64.0);
  double hi = std::log(64.0);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int i = 0; i < 80; ++i) {
    const double a = hi - g * (hi - lo);
    const double b = lo + g * (hi - lo);
    if (negative_log_likelihood(margins, truth, std::exp(a)) <
        negative_log_likelihood(margins, truth, std::exp(b))) {
      hi = b;
    } else {
      lo = a;
    }
  }
  return std::exp(0.5 * (lo + hi));
}

double expected_calibration_error(const std::vector<double>& confidence,
                                  const std::vector<bool>& correct, std::size_t bins) {
  if (confidence.empty() || bins == 0) {
    return 0.0;
  }
  std::vector<double> conf_sum(bins, 0.0);
  std::vector<double> hits(bins, 0.0);
  std::vector<double> count(bins, 0.0);
  for (std::size_t i = 0; i < confidence.size(); ++i) {
    const auto b = std::min(bins - 1, static_cast<std::size_t>(confidence[i] * static_cast<double>(bins)));
    conf_sum[b] += confidence[i];
    hits[b] += correct[i] ? 1.0 : 0.0;
    count[b] += 1.0;
  }
  double ece = 0.0;
  for (std::size_t b = 0; b < bins; ++b) {
    if (count[b] > 0.0) {
      ece += std::fabs(hits[b] - conf_sum[b]) / static_cast<double>(confidence.size());
    }
  }
  return ece;
}

}  // namespace lidarwx::train
