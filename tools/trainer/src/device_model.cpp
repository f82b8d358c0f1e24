// Float model <-> fixed-point device model, model files, device-path evaluation.
#include <cmath>
#include <cstdio>

#include "lidarwx/train/training.hpp"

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
    device.calibration_q16[c] = quantize_weight(kLog2E, 16, clipped);  // temperature 1
  }
  device.regression_heads = 0;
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
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    *error = path + ": cannot open";
    return false;
  }
  std::vector<std::uint8_t> bytes;
  std::uint8_t chunk[4096];
  std::size_t n = 0;
  while ((n = std::fread(chunk, 1, sizeof chunk, file)) > 0) {
    bytes.insert(bytes.end(), chunk, chunk + n);
  }
  std::fclose(file);
  const ModelCheck check = parse_model(bytes.data(), bytes.size(), expected, model);
  if (check != ModelCheck::ok) {
    *error = path + ": " + to_string(check);
    return false;
  }
  return true;
}

EvalResult evaluate(const LinearWeatherModel& model, const std::vector<Frame>& frames,
                    const FloatModel* reference) {
  EvalResult result;
  for (const Frame& frame : frames) {
    QuantizedFeatures q;
    if (quantize_features(frame.features, model, &q, &result.clipped) != Status::ok) {
      continue;
    }
    const WeatherDecision decision = classify(q, model);
    result.device.add(frame.cls, decision.cls);
    ++result.frames;
    if (reference != nullptr && predict(*reference, frame.features) == decision.cls) {
      ++result.agreement;
    }
  }
  return result;
}

}  // namespace lidarwx::train
