#include "lidarwx/weather_status.hpp"

namespace lidarwx {
namespace {

std::uint16_t saturate16(std::uint32_t v) {
  return v > UINT16_MAX ? static_cast<std::uint16_t>(UINT16_MAX) : static_cast<std::uint16_t>(v);
}

}  // namespace

const char* to_string(SystemState state) {
  switch (state) {
    case SystemState::init: return "init";
    case SystemState::valid: return "valid";
    case SystemState::degraded_input: return "degraded_input";
    case SystemState::sensor_timeout: return "sensor_timeout";
    case SystemState::model_mismatch: return "model_mismatch";
    case SystemState::fault: return "fault";
  }
  return "unknown";
}

Status validate(const StatusTrackerConfig& config) {
  if (validate(config.hysteresis) != Status::ok || config.smoothing_shift > kMaxSmoothingShift ||
      config.sensor_timeout_us <= 0 || config.quality_window_frames == 0U ||
      config.quality_window_frames > kMaxQualityWindowFrames ||
      config.degraded_incomplete_frames == 0U ||
      config.degraded_incomplete_frames > config.quality_window_frames ||
      config.degraded_loss_permille > 999U) {
    return Status::invalid_argument;
  }
  return Status::ok;
}

Status StatusTracker::configure(const StatusTrackerConfig& config) {
  if (validate(config) != Status::ok) {
    return Status::invalid_argument;
  }
  const bool model_available = model_available_;
  const std::uint8_t heads = regression_heads_;
  const bool fault = fault_;
  *this = StatusTracker{};
  config_ = config;
  model_available_ = model_available;
  regression_heads_ = heads;
  fault_ = fault;
  hysteresis_.reset(config.hysteresis, WeatherClass::clear);
  refresh_state();
  return Status::ok;
}

void StatusTracker::set_model(bool available, std::uint8_t regression_heads) {
  model_available_ = available;
  regression_heads_ = regression_heads;
  refresh_state();
  refresh_weather_fields();
}

void StatusTracker::set_fault(bool fault) {
  fault_ = fault;
  refresh_state();
  refresh_weather_fields();
}

void StatusTracker::note_packet(MonotonicUs receive_time_us) {
  if (!have_packet_ || receive_time_us > last_packet_us_) {
    last_packet_us_ = receive_time_us;
  }
  have_packet_ = true;
}

void StatusTracker::note_frame(const FrameInfo& info, const WeatherDecision* decision) {
  if (info.index == 0U && !info.begun_at_cut) {
    return;  // the partial revolution every stream starts with says nothing about quality
  }
  if (recovering_) {
    if (!info.complete) {
      return;  // frames spanning the outage
    }
    recovering_ = false;
  }
  WindowEntry& entry = window_[window_next_];
  entry.packets = saturate16(info.packets);
  entry.missing = saturate16(info.missing_packets);
  entry.complete = info.complete;
  window_next_ = static_cast<std::uint8_t>((window_next_ + 1U) % config_.quality_window_frames);
  if (window_used_ < config_.quality_window_frames) {
    window_used_ = static_cast<std::uint8_t>(window_used_ + 1U);
  }
  refresh_window_summary();
  if (info.complete && decision != nullptr) {
    add_evidence(*decision);
  }
  refresh_state();
  refresh_weather_fields();
}

void StatusTracker::update(MonotonicUs now) {
  if (!started_) {
    started_ = true;
    if (!have_packet_) {
      last_packet_us_ = now;  // the time-out runs from the first update
    }
  }
  timed_out_ = now - last_packet_us_ >= config_.sensor_timeout_us;
  if (timed_out_) {
    recovering_ = true;
    window_used_ = 0;
    window_next_ = 0;
    refresh_window_summary();
  }
  refresh_state();
  refresh_weather_fields();
}

void StatusTracker::add_evidence(const WeatherDecision& decision) {
  have_evidence_ = true;
  if (status_.evidence_frames != UINT32_MAX) {
    status_.evidence_frames += 1U;
  }
  const bool changed = hysteresis_.add_frame(decision.cls, decision.confidence_q16);
  const WeatherClass reported = hysteresis_.reported();
  if (changed) {
    confidence_.reset();
    if (reported == WeatherClass::fog) {
      mor_.reset();
    } else if (reported == WeatherClass::rain) {
      rain_rate_.reset();
    }
  }
  const std::uint8_t shift = config_.smoothing_shift;
  confidence_.add(decision.probability_q16[static_cast<std::size_t>(reported)], shift);
  if (decision.cls == WeatherClass::fog && decision.mor_m > 0) {
    mor_.add(decision.mor_m, shift);
  }
  if (decision.cls == WeatherClass::rain) {
    rain_rate_.add(decision.rain_rate_q8, shift);
  }
}

void StatusTracker::refresh_window_summary() {
  std::uint32_t packets = 0;
  std::uint32_t missing = 0;
  std::uint8_t incomplete = 0;
  for (std::uint8_t i = 0; i < window_used_; ++i) {
    packets += window_[i].packets;
    missing += window_[i].missing;
    if (!window_[i].complete) {
      incomplete = static_cast<std::uint8_t>(incomplete + 1U);
    }
  }
  const std::uint32_t total = packets + missing;  // <= 16 * 2 * 65535: no overflow
  status_.loss_permille =
      total == 0U ? std::uint16_t{0}
                  : static_cast<std::uint16_t>((std::uint64_t{missing} * 1000U) / total);
  status_.incomplete_in_window = incomplete;
}

void StatusTracker::refresh_weather_fields() {
  const WeatherClass reported = hysteresis_.reported();
  status_.weather = reported;
  status_.confidence_q16 = confidence_.has_value() ? saturate16(static_cast<std::uint32_t>(
                                                         confidence_.value()))
                                                   : 0U;
  status_.mor_available = status_.valid && reported == WeatherClass::fog &&
                          (regression_heads_ & kHeadLog2Mor) != 0U && mor_.has_value();
  status_.mor_m = status_.mor_available ? mor_.value() : 0;
  status_.rain_rate_available = status_.valid && reported == WeatherClass::rain &&
                                (regression_heads_ & kHeadRainRate) != 0U &&
                                rain_rate_.has_value();
  status_.rain_rate_q8 =
      status_.rain_rate_available ? saturate16(static_cast<std::uint32_t>(rain_rate_.value()))
                                  : 0U;
}

void StatusTracker::refresh_state() {
  SystemState state = SystemState::valid;
  if (fault_) {
    state = SystemState::fault;
  } else if (!model_available_) {
    state = SystemState::model_mismatch;
  } else if (timed_out_ || recovering_) {
    state = SystemState::sensor_timeout;
  } else if (!have_evidence_) {
    state = SystemState::init;
  } else if (status_.incomplete_in_window >= config_.degraded_incomplete_frames ||
             status_.loss_permille > config_.degraded_loss_permille) {
    state = SystemState::degraded_input;
  }
  status_.state = state;
  status_.valid = state == SystemState::valid || state == SystemState::degraded_input;
}

}  // namespace lidarwx
