#include "lidarwx/weather_hysteresis.hpp"

namespace lidarwx {

Status validate(const HysteresisConfig& config) {
  if (config.enter_frames == 0U || config.leave_frames == 0U || config.switch_frames == 0U) {
    return Status::invalid_argument;
  }
  return Status::ok;
}

std::uint8_t hysteresis_threshold(const HysteresisConfig& config, WeatherClass from,
                                  WeatherClass to) {
  if (from == to) {
    return 0U;
  }
  if (from == WeatherClass::clear || from == WeatherClass::not_assessable ||
      to == WeatherClass::not_assessable) {
    return config.enter_frames;
  }
  if (to == WeatherClass::clear) {
    return config.leave_frames;
  }
  return config.switch_frames;
}

void WeatherHysteresis::reset(const HysteresisConfig& config) {
  config_ = config;
  has_class_ = false;
  reported_ = WeatherClass::clear;
  counters_.fill(0U);
}

void WeatherHysteresis::reset(const HysteresisConfig& config, WeatherClass initial) {
  reset(config);
  has_class_ = true;
  reported_ = initial;
}

void WeatherHysteresis::decay_all_except(std::size_t keep) {
  for (std::size_t c = 0; c < counters_.size(); ++c) {
    if (c != keep && counters_[c] > 0U) {
      counters_[c] = static_cast<std::uint8_t>(counters_[c] - 1U);
    }
  }
}

bool WeatherHysteresis::add_frame(WeatherClass cls, std::uint16_t confidence_q16) {
  const auto k = static_cast<std::size_t>(cls);
  if (k >= kReportedClassCount || confidence_q16 < config_.min_confidence_q16 ||
      (has_class_ && cls == reported_)) {
    decay_all_except(kReportedClassCount);
    return false;
  }
  decay_all_except(k);
  if (counters_[k] < UINT8_MAX) {
    counters_[k] = static_cast<std::uint8_t>(counters_[k] + 1U);
  }
  const std::uint8_t threshold =
      has_class_ ? hysteresis_threshold(config_, reported_, cls) : config_.enter_frames;
  if (counters_[k] < threshold) {
    return false;
  }
  has_class_ = true;
  reported_ = cls;
  counters_.fill(0U);
  return true;
}

}  // namespace lidarwx
