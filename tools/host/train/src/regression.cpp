// The regression heads: log2(MOR) over the fog frames, the rain rate over the rain frames,
// ridge least squares on the classifier's standardised features (Eigen), and the same heads
// refitted without each source for the intervals (interval.cpp).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "lidarwx/train/training.hpp"

namespace lidarwx::train {
namespace {

/// Small ridge: the features are strongly correlated (N1 and N2, the three means).
constexpr double kRidge = 1e-2;

bool ridge(const std::vector<const Frame*>& rows, const FloatModel& model,
           double (*target)(const Frame&), FeatureSet set,
           std::array<double, kFeatureCount + 1>* out) {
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
      x(i, static_cast<Eigen::Index>(f)) = uses(set, f) ? z_value(model, frame.features, f) : 0.0;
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
    const auto f = static_cast<std::size_t>(k);
    (*out)[f] = f == kFeatureCount || uses(set, f) ? w(k) : 0.0;  // a zero column: exactly 0
  }
  return w.allFinite();
}

double log2_mor(const Frame& f) { return std::log2(f.mor_m); }
double rain_rate(const Frame& f) { return f.rain_mm_h; }

bool is_fog_row(const Frame& f) { return f.cls == WeatherClass::fog && f.mor_m > 0.0; }
bool is_rain_row(const Frame& f) { return f.cls == WeatherClass::rain && f.rain_mm_h > 0.0; }

double predict_head(const FloatModel& model, const std::array<double, kFeatureCount + 1>& w,
                    const FeatureVector& x) {
  double y = w[kFeatureCount];
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    y += w[f] * z_value(model, x, f);
  }
  return y;
}

/// Each source's rows predicted by the head refitted on the rows of every other source.
std::vector<HeldOutEstimate> held_out(const std::vector<Frame>& frames, const FloatModel& model,
                                      bool (*row)(const Frame&), double (*target)(const Frame&),
                                      double (*level)(const Frame&), FeatureSet set) {
  std::vector<const Frame*> rows;
  std::vector<std::string> sources;  // first-seen order
  for (const Frame& frame : frames) {
    if (!row(frame)) continue;
    rows.push_back(&frame);
    if (std::find(sources.begin(), sources.end(), frame.source) == sources.end()) {
      sources.push_back(frame.source);
    }
  }
  std::vector<HeldOutEstimate> out;
  for (const std::string& source : sources) {
    std::vector<const Frame*> fit_rows;
    for (const Frame* r : rows) {
      if (r->source != source) fit_rows.push_back(r);
    }
    std::array<double, kFeatureCount + 1> w{};
    if (!ridge(fit_rows, model, target, set, &w)) continue;
    for (const Frame* r : rows) {
      if (r->source == source) {
        out.push_back(HeldOutEstimate{source, level(*r), target(*r),
                                      predict_head(model, w, r->features)});
      }
    }
  }
  return out;
}

double mor_level(const Frame& f) { return f.mor_m; }
double rain_level(const Frame& f) { return f.rain_mm_h; }

}  // namespace

std::vector<HeldOutEstimate> held_out_log2_mor(const std::vector<Frame>& frames,
                                               const FloatModel& model, FeatureSet set) {
  return held_out(frames, model, is_fog_row, log2_mor, mor_level, set);
}

std::vector<HeldOutEstimate> held_out_rain_rate(const std::vector<Frame>& frames,
                                                const FloatModel& model, FeatureSet set) {
  return held_out(frames, model, is_rain_row, rain_rate, rain_level, set);
}

void fit_regression(const std::vector<Frame>& frames, FloatModel* model, FeatureSet set) {
  std::vector<const Frame*> fog;
  std::vector<const Frame*> rain;
  for (const Frame& frame : frames) {
    if (is_fog_row(frame)) {
      fog.push_back(&frame);
    } else if (is_rain_row(frame)) {
      rain.push_back(&frame);
    }
  }
  model->has_regression = ridge(fog, *model, log2_mor, set, &model->log2_mor) &&
                          ridge(rain, *model, rain_rate, set, &model->rain_rate);
}

}  // namespace lidarwx::train
