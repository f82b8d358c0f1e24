// Intervals of the regression heads: conformal offsets at the 10th and 90th percentiles of
// the out-of-fold residuals (each source predicted by the head refitted without it), and
// their coverage, judged cross-conformally so that no source's frames set its own offsets.
#include <algorithm>
#include <cmath>
#include <map>

#include "lidarwx/train/training.hpp"

namespace lidarwx::train {

double quantile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double at = std::clamp(p, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(at));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  const double t = at - static_cast<double>(below);
  return values[below] + t * (values[above] - values[below]);
}

IntervalOffsets interval_offsets(const std::vector<double>& residuals) {
  IntervalOffsets o;
  o.low = std::min(quantile(residuals, kIntervalLowQuantile), 0.0);
  o.high = std::max(quantile(residuals, kIntervalHighQuantile), 0.0);
  return o;
}

double to_linear(HeadUnits units, double head_value) {
  return units == HeadUnits::log2 ? std::exp2(head_value) : head_value;
}

double factor_error(double truth_linear, double predicted_linear) {
  const double t = std::max(truth_linear, kMinRainForFactor);
  const double p = std::max(predicted_linear, kMinRainForFactor);
  return std::max(t, p) / std::min(t, p);
}

CoverageReport coverage_of(const std::vector<IntervalSample>& samples) {
  std::map<double, std::pair<CoverageRow, std::vector<double>>> by_level;
  std::vector<double> all_factors;
  CoverageReport report;
  for (const IntervalSample& s : samples) {
    auto& [row, factors] = by_level[s.level];
    row.level = s.level;
    const bool covered = s.low <= s.truth && s.truth <= s.high;
    const double factor = factor_error(s.truth, s.point);
    ++row.frames;
    ++report.total.frames;
    row.covered += covered ? 1U : 0U;
    report.total.covered += covered ? 1U : 0U;
    factors.push_back(factor);
    all_factors.push_back(factor);
  }
  for (auto& [level, entry] : by_level) {
    entry.first.median_factor_error = quantile(entry.second, 0.5);
    report.levels.push_back(entry.first);
  }
  report.total.median_factor_error = quantile(all_factors, 0.5);
  return report;
}

CoverageReport cross_conformal_coverage(const std::vector<HeldOutEstimate>& estimates,
                                        HeadUnits units) {
  std::map<std::string, IntervalOffsets> offsets_without;  // source -> offsets of the others
  for (const HeldOutEstimate& e : estimates) {
    if (offsets_without.count(e.source) != 0U) continue;
    std::vector<double> residuals;
    for (const HeldOutEstimate& other : estimates) {
      if (other.source != e.source) residuals.push_back(other.truth - other.predicted);
    }
    offsets_without[e.source] = interval_offsets(residuals);
  }
  std::vector<IntervalSample> samples;
  for (const HeldOutEstimate& e : estimates) {
    const IntervalOffsets& o = offsets_without[e.source];
    samples.push_back(IntervalSample{e.level, to_linear(units, e.truth),
                                     to_linear(units, e.predicted + o.low),
                                     to_linear(units, e.predicted + o.high),
                                     to_linear(units, e.predicted)});
  }
  return coverage_of(samples);
}

void fit_intervals(const std::vector<Frame>& frames, FloatModel* model,
                   CoverageReport* mor_report, CoverageReport* rain_report, FeatureSet set) {
  const std::vector<HeldOutEstimate> mor = held_out_log2_mor(frames, *model, set);
  const std::vector<HeldOutEstimate> rain = held_out_rain_rate(frames, *model, set);
  *mor_report = cross_conformal_coverage(mor, HeadUnits::log2);
  *rain_report = cross_conformal_coverage(rain, HeadUnits::linear);
  auto residuals = [](const std::vector<HeldOutEstimate>& estimates) {
    std::vector<double> r;
    for (const HeldOutEstimate& e : estimates) r.push_back(e.truth - e.predicted);
    return r;
  };
  const IntervalOffsets m = interval_offsets(residuals(mor));
  const IntervalOffsets r = interval_offsets(residuals(rain));
  model->log2_mor_low = m.low;
  model->log2_mor_high = m.high;
  model->rain_low = r.low;
  model->rain_high = r.high;
  model->has_intervals = model->has_regression && !mor.empty() && !rain.empty();
}

}  // namespace lidarwx::train
