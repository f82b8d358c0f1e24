#include "support/cyclic_fakes.hpp"

#include <cmath>
#include <cstring>

namespace lidarwx::test {

MonotonicUs packet_receive_time(MonotonicUs start, std::uint64_t index) {
  return start + static_cast<MonotonicUs>((index * 1327104U + 500U) / 1000U);
}

SimulatedSensor::SimulatedSensor(MonotonicUs start, const StreamSpec& spec)
    : spec_(spec), stream_(spec), start_(start), now_(start) {}

bool SimulatedSensor::poll(std::uint8_t* buffer, std::size_t capacity, std::size_t& size,
                           MonotonicUs& receive_time_us) {
  for (;;) {
    const MonotonicUs t = packet_receive_time(start_, index_);
    if (t > now_) return false;
    ++index_;
    const bool dropped = (drop_every != 0 && index_ % drop_every == 0) ||
                         (t >= outage_from && t < outage_until);
    if (dropped) {
      stream_.skip(1);
      continue;
    }
    const Packet p = stream_.next(uniform_filler(spec_.mode, {distance_raw, 60},
                                                 {static_cast<std::uint16_t>(distance_raw + 50), 20}));
    if (capacity < p.size()) return false;
    std::memcpy(buffer, p.data(), p.size());
    size = p.size();
    receive_time_us = t;
    last_receive_ = t;
    ++sent_;
    return true;
  }
}

bool VectorSource::poll(std::uint8_t* buffer, std::size_t capacity, std::size_t& size,
                        MonotonicUs& receive_time_us) {
  if (next_ >= packets_->size() || (*times_)[next_] > now_) return false;
  const Packet& p = (*packets_)[next_];
  if (capacity < p.size()) return false;
  std::memcpy(buffer, p.data(), p.size());
  size = p.size();
  receive_time_us = (*times_)[next_];
  ++next_;
  return true;
}

CanSendResult RecordingSink::send(const CanFrame& frame) {
  attempts.push_back({now_, frame});
  CanSendResult r = CanSendResult::queued;
  if (script_pos_ < script.size()) r = script[script_pos_++];
  if (r == CanSendResult::queued) queued.push_back({now_, frame});
  return r;
}

ModelImage one_feature_model() {
  ModelImage image{};
  LinearWeatherModel& m = image.tables;
  for (FeatureScaling& s : m.scaling) {
    s.exponent = 0;
    s.shift = 16;
    s.scale_q = 0;  // z = 0: the feature does not matter
  }
  const auto f = static_cast<std::size_t>(Feature::mean_r_echo1);
  m.scaling[f].exponent = 8;            // x_q = x * 256 (metres)
  m.scaling[f].mean_q = 10 * 256;       // mu = 10 m
  m.scaling[f].scale_q = 1 << 24;       // s = 1 / m: 2^(16 - 8 + 16)
  m.scaling[f].fill_q = m.scaling[f].mean_q;
  m.classes[static_cast<std::size_t>(WeatherClass::clear)].weight_q16[f] = 1 << 16;
  m.classes[static_cast<std::size_t>(WeatherClass::fog)].weight_q16[f] = -(1 << 16);
  m.classes[static_cast<std::size_t>(WeatherClass::rain)].bias_q16 = -(10 << 16);
  m.calibration_q16 = {94548, 94548, 94548};  // log2(e): temperature 1
  m.regression_heads = kHeadLog2Mor;
  m.log2_mor.bias_q16 = static_cast<std::int32_t>(std::lround(std::log2(60.0) * 65536.0));
  return image;
}

}  // namespace lidarwx::test
