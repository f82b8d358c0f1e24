#include "lidarwx/weather_status.hpp"

#include "lidarwx/fixed_point.hpp"

namespace lidarwx {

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
      config.degraded_loss_permille > 999U || config.evidence_max_loss_permille > 999U) {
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
  hysteresis_.reset(config.hysteresis);  // no class until enter_frames frames agree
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
  if (recovering_ && skip_spanning_frame_) {
    skip_spanning_frame_ = false;
    if (!info.complete) {
      return;  // begun before the outage (or the stream's first, partial revolution)
    }
  }
  if (info.spans_timelines || (info.index == 0U && !info.begun_at_cut)) {
    // The partial revolution a stream starts with, and the frame a new timeline began in
    // (a reboot, a time resync, a looped replay), say nothing about input quality.
    return;
  }
  WindowEntry& entry = window_[window_next_];
  entry.packets = saturate<std::uint16_t>(info.packets);
  entry.missing = saturate<std::uint16_t>(info.missing_packets);
  entry.complete = info.complete;
  window_next_ = static_cast<std::uint8_t>((window_next_ + 1U) % config_.quality_window_frames);
  if (window_used_ < config_.quality_window_frames) {
    window_used_ = static_cast<std::uint8_t>(window_used_ + 1U);
  }
  refresh_window_summary();
  const bool evidence = is_evidence(info);
  if (recovering_ && (evidence || window_degraded())) {
    recovering_ = false;  // packets are back: the window now says VALID or DEGRADED_INPUT
  }
  if (evidence && decision != nullptr) {
    add_evidence(*decision);
    if (!decision->novelty.assessable && status_.not_assessable_frames != UINT32_MAX) {
      status_.not_assessable_frames += 1U;
    }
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
    skip_spanning_frame_ = true;
    window_used_ = 0;
    window_next_ = 0;
    refresh_window_summary();
  }
  refresh_state();
  refresh_weather_fields();
}

bool StatusTracker::is_evidence(const FrameInfo& info) const {
  if (info.complete) {
    return true;
  }
  if (!info.begun_at_cut || !info.ended_at_cut || info.overlong || info.spans_timelines) {
    return false;  // not one whole revolution
  }
  // Both ratios in permille of the frame; 64-bit: no overflow for any counter value.
  const std::uint64_t bound = config_.evidence_max_loss_permille;
  const std::uint64_t total = std::uint64_t{info.packets} + info.missing_packets;
  const std::uint32_t covered =
      info.coverage_cdeg > kFullTurnCdeg ? kFullTurnCdeg : info.coverage_cdeg;
  const std::uint64_t uncovered = kFullTurnCdeg - covered;
  return total > 0U && std::uint64_t{info.missing_packets} * 1000U <= bound * total &&
         uncovered * 1000U <= bound * kFullTurnCdeg;
}

bool StatusTracker::window_degraded() const {
  return status_.incomplete_in_window >= config_.degraded_incomplete_frames ||
         status_.loss_permille > config_.degraded_loss_permille;
}

void StatusTracker::add_evidence(const WeatherDecision& decision) {
  if (status_.evidence_frames != UINT32_MAX) {
    status_.evidence_frames += 1U;
  }
  // A frame unlike the training data is evidence for no class, only for "not assessable".
  const bool changed = decision.novelty.assessable
                           ? hysteresis_.add_frame(decision.cls, decision.confidence_q16)
                           : hysteresis_.add_frame(WeatherClass::not_assessable, UINT16_MAX);
  if (!hysteresis_.has_class() || hysteresis_.reported() == WeatherClass::not_assessable) {
    return;  // no class is reported, so nothing to smooth
  }
  const WeatherClass reported = hysteresis_.reported();
  if (changed) {
    confidence_.reset();
    if (reported == WeatherClass::fog) {
      mor_.reset();
      mor_low_.reset();
      mor_high_.reset();
    } else if (reported == WeatherClass::rain) {
      rain_rate_.reset();
      rain_low_.reset();
      rain_high_.reset();
    }
  }
  if (!decision.novelty.assessable) {
    return;  // carries no confidence and no quantities
  }
  const std::uint8_t shift = config_.smoothing_shift;
  confidence_.add(decision.probability_q16[static_cast<std::size_t>(reported)], shift);
  if (decision.cls == WeatherClass::fog && decision.mor_m > 0) {
    mor_.add(decision.mor_m, shift);
    // Same samples and shift as the point: the smoothed bounds keep low <= point <= high.
    mor_low_.add(decision.mor_low_m, shift);
    mor_high_.add(decision.mor_high_m, shift);
  }
  if (decision.cls == WeatherClass::rain) {
    rain_rate_.add(decision.rain_rate_q8, shift);
    rain_low_.add(decision.rain_low_q8, shift);
    rain_high_.add(decision.rain_high_q8, shift);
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
  status_.confidence_q16 =
      confidence_.has_value() && reported != WeatherClass::not_assessable
          ? saturate<std::uint16_t>(static_cast<std::uint32_t>(confidence_.value()))
          : 0U;
  status_.mor_available = status_.valid && reported == WeatherClass::fog &&
                          (regression_heads_ & kHeadLog2Mor) != 0U && mor_.has_value();
  status_.mor_m = status_.mor_available ? mor_.value() : 0;
  status_.rain_rate_available = status_.valid && reported == WeatherClass::rain &&
                                (regression_heads_ & kHeadRainRate) != 0U && rain_rate_.has_value();
  status_.rain_rate_q8 =
      status_.rain_rate_available
          ? saturate<std::uint16_t>(static_cast<std::uint32_t>(rain_rate_.value()))
          : 0U;
  // The intervals follow their point value, when the model has them.
  const bool intervals = (regression_heads_ & kHeadIntervals) != 0U;
  status_.mor_interval_available = status_.mor_available && intervals;
  status_.mor_low_m = status_.mor_interval_available ? mor_low_.value() : 0;
  status_.mor_high_m = status_.mor_interval_available ? mor_high_.value() : 0;
  status_.rain_interval_available = status_.rain_rate_available && intervals;
  status_.rain_low_q8 = status_.rain_interval_available
                            ? saturate<std::uint16_t>(static_cast<std::uint32_t>(rain_low_.value()))
                            : 0U;
  status_.rain_high_q8 =
      status_.rain_interval_available
          ? saturate<std::uint16_t>(static_cast<std::uint32_t>(rain_high_.value()))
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
  } else if (window_degraded()) {
    state = SystemState::degraded_input;
  } else if (!hysteresis_.has_class()) {
    state = SystemState::init;
  }
  status_.state = state;
  // NotAssessable is a reported state of the weather, not of the system: the state stays
  // VALID (or DEGRADED_INPUT) and WeatherValid is 0, so no consumer acts on a class.
  status_.valid = hysteresis_.has_class() &&
                  hysteresis_.reported() != WeatherClass::not_assessable &&
                  (state == SystemState::valid || state == SystemState::degraded_input);
  status_.not_assessable = hysteresis_.has_class() &&
                           hysteresis_.reported() == WeatherClass::not_assessable &&
                           (state == SystemState::valid || state == SystemState::degraded_input);
}

}  // namespace lidarwx
