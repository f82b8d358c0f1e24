// Confusion matrix and the paper's per-class rates.
#include <cmath>

#include "lidarwx/train/training.hpp"

namespace lidarwx::train {
namespace {

double ratio(std::size_t num, std::size_t den) {
  return den == 0 ? 0.0 : static_cast<double>(num) / static_cast<double>(den);
}

}  // namespace

void Confusion::add(WeatherClass truth, WeatherClass predicted) {
  ++count[static_cast<std::size_t>(truth)][static_cast<std::size_t>(predicted)];
}

Confusion& Confusion::operator+=(const Confusion& other) {
  for (std::size_t t = 0; t < kClassCount; ++t) {
    for (std::size_t p = 0; p < kClassCount; ++p) {
      count[t][p] += other.count[t][p];
    }
  }
  return *this;
}

Confusion& Confusion::operator-=(const Confusion& other) {
  for (std::size_t t = 0; t < kClassCount; ++t) {
    for (std::size_t p = 0; p < kClassCount; ++p) {
      count[t][p] -= other.count[t][p];
    }
  }
  return *this;
}

std::size_t Confusion::samples(std::size_t c) const {
  std::size_t n = 0;
  for (std::size_t p = 0; p < kClassCount; ++p) {
    n += count[c][p];
  }
  return n;
}

double Confusion::tpr(std::size_t c) const { return ratio(count[c][c], samples(c)); }

double Confusion::fpr(std::size_t c) const {
  std::size_t fp = 0, negatives = 0;
  for (std::size_t t = 0; t < kClassCount; ++t) {
    if (t != c) {
      fp += count[t][c];
      negatives += samples(t);
    }
  }
  return ratio(fp, negatives);
}

double Confusion::iou(std::size_t c) const {
  std::size_t fp = 0;
  for (std::size_t t = 0; t < kClassCount; ++t) {
    fp += t != c ? count[t][c] : 0U;
  }
  const std::size_t fn = samples(c) - count[c][c];
  return ratio(count[c][c], count[c][c] + fp + fn);
}

double Confusion::mean_iou() const {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t c = 0; c < kClassCount; ++c) {
    std::size_t predicted = 0;
    for (std::size_t t = 0; t < kClassCount; ++t) {
      predicted += count[t][c];
    }
    if (samples(c) + predicted > 0) {
      sum += iou(c);
      ++n;
    }
  }
  return n == 0 ? 0.0 : sum / static_cast<double>(n);
}

double jackknife_standard_error(const std::vector<Confusion>& fold_confusions) {
  const std::size_t n = fold_confusions.size();
  if (n < 2) {
    return 0.0;
  }
  Confusion total;
  for (const Confusion& fold : fold_confusions) {
    total += fold;
  }
  std::vector<double> left_out(n);
  double mean = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    Confusion rest = total;
    rest -= fold_confusions[i];
    left_out[i] = rest.mean_iou();
    mean += left_out[i] / static_cast<double>(n);
  }
  double squares = 0.0;
  for (const double v : left_out) {
    squares += (v - mean) * (v - mean);
  }
  return std::sqrt(static_cast<double>(n - 1) / static_cast<double>(n) * squares);
}

}  // namespace lidarwx::train
