// The regression heads: log2(MOR) over the fog frames, the rain rate over the rain frames,
// ridge least squares on the classifier's standardised features (Eigen).
#include <Eigen/Dense>
#include <cmath>

#include "lidarwx/train/training.hpp"

namespace lidarwx::train {
namespace {

/// Small ridge: the features are strongly correlated (N1 and N2, the three means).
constexpr double kRidge = 1e-2;

bool ridge(const std::vector<const Frame*>& rows, const FloatModel& model,
           double (*target)(const Frame&), std::array<double, kFeatureCount + 1>* out) {
  const auto n = static_cast<Eigen::Index>(rows.size());
  constexpr auto d = static_cast<Eigen::Index>(kFeatureCount + 1);
  if (n < d) {
    return false;
  }
  Eigen::MatrixXd x(n, d);
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Frame& frame = *rows[static_cast<std::size_t>(i)];
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      x(i, static_cast<Eigen::Index>(f)) = z_value(model, frame.features, f);
    }
    x(i, d - 1) = 1.0;
    y(i) = target(frame);
  }
  Eigen::MatrixXd a = x.transpose() * x;
  for (Eigen::Index k = 0; k + 1 < d; ++k) {  // the bias is not shrunk
    a(k, k) += kRidge * static_cast<double>(n);
  }
  const Eigen::VectorXd w = a.ldlt().solve(x.transpose() * y);
  for (Eigen::Index k = 0; k < d; ++k) {
    (*out)[static_cast<std::size_t>(k)] = w(k);
  }
  return w.allFinite();
}

double log2_mor(const Frame& f) { return std::log2(f.mor_m); }
double rain_rate(const Frame& f) { return f.rain_mm_h; }

}  // namespace

void fit_regression(const std::vector<Frame>& frames, FloatModel* model) {
  std::vector<const Frame*> fog;
  std::vector<const Frame*> rain;
  for (const Frame& frame : frames) {
    if (frame.cls == WeatherClass::fog && frame.mor_m > 0.0) {
      fog.push_back(&frame);
    } else if (frame.cls == WeatherClass::rain && frame.rain_mm_h > 0.0) {
      rain.push_back(&frame);
    }
  }
  model->has_regression = ridge(fog, *model, log2_mor, &model->log2_mor) &&
                          ridge(rain, *model, rain_rate, &model->rain_rate);
}

}  // namespace lidarwx::train
