// Float model <-> fixed-point device model, model files, device-path evaluation.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "lidarwx/train/training.hpp"
#include "lidarwx/linux/model_file.hpp"

namespace lidarwx::train {
namespace {

int clamp_int(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

/// Largest k with 2^(k-1) <= value < 2^k (value > 0).
int ceil_exponent(double value) {
  int k = 0;
  std::frexp(value, &k);
  return k;
}

constexpr double kLog2E = 1.4426950408889634;

}  // namespace

LinearWeatherModel to_device(const FloatModel& model, std::uint32_t* clipped) {
  LinearWeatherModel device{};
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    FeatureScaling& s = device.scaling[f];
    const double range = std::fmax(model.max_abs[f], std::fabs(model.mean[f]));
    // x * 2^e within 2^30: a factor two of margin below the int32 limit.
    const int e = range > 0.0 ? clamp_int(30 - ceil_exponent(range), kMinFeatureExponent,
                                          kMaxFeatureExponent) : 0;
    s.exponent = static_cast<std::int8_t>(e);
    s.mean_q = quantize_weight(model.mean[f], e, clipped);
    s.fill_q = s.mean_q;
    if (model.inv_std[f] > 0.0) {  // scale_q below 2^30: as many bits as fit
      const int shift = clamp_int(14 - ceil_exponent(model.inv_std[f]) + e, 0, kMaxScaleShift);
      s.shift = static_cast<std::uint8_t>(shift);
      s.scale_q = quantize_weight(model.inv_std[f], 16 - e + shift, clipped);
    } else {
      s.shift = 16;
      s.scale_q = 0;
    }
  }
  for (std::size_t c = 0; c < kClassCount; ++c) {
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      device.classes[c].weight_q16[f] = quantize_weight(model.weight[c][f], kWeightFracBits, clipped);
    }
    device.classes[c].bias_q16 = quantize_weight(model.bias[c], kWeightFracBits, clipped);
    device.calibration_q16[c] = quantize_weight(kLog2E / model.temperature, 16, clipped);
  }
  device.regression_heads = 0;
  if (model.has_regression) {
    auto head = [clipped](const std::array<double, kFeatureCount + 1>& w, LinearHead* out) {
      for (std::size_t f = 0; f < kFeatureCount; ++f) {
        out->weight_q16[f] = quantize_weight(w[f], kWeightFracBits, clipped);
      }
      out->bias_q16 = quantize_weight(w[kFeatureCount], kWeightFracBits, clipped);
    };
    head(model.log2_mor, &device.log2_mor);
    head(model.rain_rate, &device.rain_rate);
    device.regression_heads = kHeadLog2Mor | kHeadRainRate;
    if (model.has_intervals) {  // low <= 0 <= high survives the rounding (half away from 0)
      device.intervals.log2_mor_low_q16 = quantize_weight(model.log2_mor_low, 16, clipped);
      device.intervals.log2_mor_high_q16 = quantize_weight(model.log2_mor_high, 16, clipped);
      device.intervals.rain_low_q16 = quantize_weight(model.rain_low, 16, clipped);
      device.intervals.rain_high_q16 = quantize_weight(model.rain_high, 16, clipped);
      device.regression_heads = static_cast<std::uint8_t>(device.regression_heads | kHeadIntervals);
    }
  }
  return device;
}

FloatModel to_float(const LinearWeatherModel& device) {
  FloatModel model;
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    const FeatureScaling& s = device.scaling[f];
    model.mean[f] = std::ldexp(static_cast<double>(s.mean_q), -s.exponent);
    model.inv_std[f] = std::ldexp(static_cast<double>(s.scale_q), s.exponent - 16 - s.shift);
    model.max_abs[f] = std::fabs(model.mean[f]);
  }
  for (std::size_t c = 0; c < kClassCount; ++c) {
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      model.weight[c][f] = std::ldexp(static_cast<double>(device.classes[c].weight_q16[f]), -kWeightFracBits);
    }
    model.bias[c] = std::ldexp(static_cast<double>(device.classes[c].bias_q16), -kWeightFracBits);
  }
  if (device.calibration_q16[0] > 0) {
    model.temperature = kLog2E / std::ldexp(static_cast<double>(device.calibration_q16[0]), -16);
  }
  auto head = [](const LinearHead& h, std::array<double, kFeatureCount + 1>* w) {
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      (*w)[f] = std::ldexp(static_cast<double>(h.weight_q16[f]), -kWeightFracBits);
    }
    (*w)[kFeatureCount] = std::ldexp(static_cast<double>(h.bias_q16), -kWeightFracBits);
  };
  head(device.log2_mor, &model.log2_mor);
  head(device.rain_rate, &model.rain_rate);
  model.has_regression = (device.regression_heads & (kHeadLog2Mor | kHeadRainRate)) ==
                         (kHeadLog2Mor | kHeadRainRate);
  model.has_intervals = (device.regression_heads & kHeadIntervals) != 0;
  model.log2_mor_low = std::ldexp(static_cast<double>(device.intervals.log2_mor_low_q16), -16);
  model.log2_mor_high = std::ldexp(static_cast<double>(device.intervals.log2_mor_high_q16), -16);
  model.rain_low = std::ldexp(static_cast<double>(device.intervals.rain_low_q16), -16);
  model.rain_high = std::ldexp(static_cast<double>(device.intervals.rain_high_q16), -16);
  return model;
}

ModelIdentity training_identity(vlp16::ReturnMode mode) {
  ModelIdentity identity;
  identity.sensor = SensorModel::vlp16;
  identity.return_mode = mode;
  identity.roi = RoiBox{};
  identity.dual_counting = DualCounting::paper;
  identity.feature_version = kFeatureDefinitionVersion;
  return identity;
}

bool write_model_file(const std::string& path, const LinearWeatherModel& model,
                      const ModelIdentity& identity, std::string* error) {
  std::vector<std::uint8_t> bytes(kModelFileSize);
  std::size_t written = 0;
  const Status status = serialize_model(model, identity, bytes.data(), bytes.size(), &written);
  if (status != Status::ok) {
    *error = std::string("cannot serialise the model: ") + to_string(status);
    return false;
  }
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) {
    *error = path + ": cannot create";
    return false;
  }
  const bool ok = std::fwrite(bytes.data(), 1, written, file) == written;
  return (std::fclose(file) == 0 && ok) || ((*error = path + ": write failed"), false);
}

bool read_model_file(const std::string& path, const ModelIdentity& expected,
                     LinearWeatherModel* model, std::string* error) {
  return host::load_model_file(path, expected, model, error);
}

namespace {

// "source condition level", e.g. "empty_road_7 fog 40".
std::string group_name(const Frame& frame) {
  char level[32] = "";
  if (frame.cls == WeatherClass::fog) {
    std::snprintf(level, sizeof level, " %g", frame.mor_m);
  } else if (frame.cls == WeatherClass::rain) {
    std::snprintf(level, sizeof level, " %g", frame.rain_mm_h);
  }
  return frame.source + " " + to_string(frame.cls) + level;
}

}  // namespace

EvalResult evaluate(const LinearWeatherModel& model, const std::vector<Frame>& frames,
                    const FloatModel* reference) {
  EvalResult result;
  std::vector<double> confidence;
  std::vector<bool> correct;
  std::map<double, std::pair<double, std::size_t>> mor_error;   // level -> (sum, n)
  std::map<double, std::pair<double, std::size_t>> rain_error;
  std::map<std::string, EvalResult::GroupResult> groups;
  std::vector<IntervalSample> mor_intervals;
  std::vector<IntervalSample> rain_intervals;
  const bool has_intervals = (model.regression_heads & kHeadIntervals) != 0;
  for (const Frame& frame : frames) {
    QuantizedFeatures q;
    quantize_features(frame.features, model, q, &result.clipped);
    const WeatherDecision decision = classify(q, model);
    result.device.add(frame.cls, decision.cls);
    ++result.frames;
    const bool assessable = decision.novelty.assessable;
    ++result.reported[static_cast<std::size_t>(frame.cls)]
                     [assessable ? static_cast<std::size_t>(decision.cls) : kClassCount];
    confidence.push_back(static_cast<double>(decision.confidence_q16) / 65536.0);
    correct.push_back(decision.cls == frame.cls);
    EvalResult::GroupResult& group = groups[group_name(frame)];
    group.truth = frame.cls;
    ++group.called[static_cast<std::size_t>(decision.cls)];
    if (assessable && frame.cls == WeatherClass::fog && decision.cls == WeatherClass::fog &&
        frame.mor_m > 0.0) {
      auto& e = mor_error[frame.mor_m];
      e.first += std::fabs(static_cast<double>(decision.mor_m) - frame.mor_m);
      ++e.second;
      if (has_intervals) {
        mor_intervals.push_back(IntervalSample{frame.mor_m, frame.mor_m,
                                               static_cast<double>(decision.mor_low_m),
                                               static_cast<double>(decision.mor_high_m),
                                               static_cast<double>(decision.mor_m)});
      }
    }
    if (assessable && frame.cls == WeatherClass::rain && decision.cls == WeatherClass::rain) {
      auto& e = rain_error[frame.rain_mm_h];
      e.first += std::fabs(static_cast<double>(decision.rain_rate_q8) / 256.0 - frame.rain_mm_h);
      ++e.second;
      if (has_intervals) {
        rain_intervals.push_back(IntervalSample{frame.rain_mm_h, frame.rain_mm_h,
                                                decision.rain_low_q8 / 256.0,
                                                decision.rain_high_q8 / 256.0,
                                                decision.rain_rate_q8 / 256.0});
      }
    }
    if (reference != nullptr) {
      result.agreement += predict(*reference, frame.features) == decision.cls ? 1U : 0U;
      const std::array<double, kClassCount> m = margins(*reference, frame.features);
      for (std::size_t c = 0; c < kClassCount; ++c) {
        const auto ref = static_cast<std::int64_t>(std::llround(std::ldexp(m[c], kScoreFracBits)));
        const std::int64_t diff = decision.score[c] > ref ? decision.score[c] - ref : ref - decision.score[c];
        result.max_score_error_q32 = std::max(result.max_score_error_q32, diff);
      }
    }
  }
  result.ece = expected_calibration_error(confidence, correct);
  result.mor_coverage = coverage_of(mor_intervals);
  result.rain_coverage = coverage_of(rain_intervals);
  for (const auto& [level, e] : mor_error) {
    result.mor_mae.emplace_back(level, e.first / static_cast<double>(e.second));
  }
  for (const auto& [level, e] : rain_error) {
    result.rain_mae.emplace_back(level, e.first / static_cast<double>(e.second));
  }
  for (auto& [name, group] : groups) {
    group.group = name;
    result.groups.push_back(group);
  }
  return result;
}

}  // namespace lidarwx::train
