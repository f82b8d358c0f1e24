// The paper's kNN baseline, host only: brute force over the training frames, on the
// paper's 16 features (the isolated-return counts are this project's addition).
#include <algorithm>

#include "lidarwx/train/training.hpp"

namespace lidarwx::train {

KnnClassifier::KnnClassifier(const std::vector<Frame>& training, std::size_t k)
    : scaling_(standardisation_of(training)), k_(k) {
  for (const Frame& frame : training) {
    std::array<double, kFeatureCount> z{};
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      z[f] = z_value(scaling_, frame.features, f);
    }
    z_.push_back(z);
    cls_.push_back(frame.cls);
  }
}

WeatherClass KnnClassifier::predict(const FeatureVector& x) const {
  std::array<double, kFeatureCount> q{};
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    q[f] = z_value(scaling_, x, f);
  }
  std::vector<std::pair<double, std::size_t>> distance(z_.size());
  for (std::size_t i = 0; i < z_.size(); ++i) {
    double d = 0.0;
    for (std::size_t f = 0; f < kPaperFeatureCount; ++f) {
      d += (z_[i][f] - q[f]) * (z_[i][f] - q[f]);
    }
    distance[i] = {d, i};  // ties broken by training order: deterministic
  }
  const std::size_t k = std::min(k_, distance.size());
  std::partial_sort(distance.begin(), distance.begin() + static_cast<long>(k), distance.end());
  std::array<std::size_t, kClassCount> votes{};
  for (std::size_t j = 0; j < k; ++j) {
    ++votes[static_cast<std::size_t>(cls_[distance[j].second])];
  }
  std::size_t best = static_cast<std::size_t>(cls_[distance[0].second]);
  for (std::size_t c = 0; c < kClassCount; ++c) {
    if (votes[c] > votes[best]) {
      best = c;
    }
  }
  return static_cast<WeatherClass>(best);
}

}  // namespace lidarwx::train
