// Asymmetric hysteresis on the per-frame weather class.
//
// Why asymmetric: reporting rain or fog too late is the dangerous error (the vehicle keeps
// trusting a degraded lidar), reporting it a little too long only costs availability. So
// the class changes quickly from clear to rain or fog and slowly back to clear.
//
// Start. After reset(config) no class is reported yet (has_class() false): every class,
// clear included, has a counter and the first class whose counter reaches enter_frames
// becomes the reported one, by the same counting rule. So the first class a consumer sees
// always rests on enter_frames frames of evidence; clear is never assumed.
// reset(config, initial) starts with `initial` reported instead (tests, a known start).
//
// Rule. One evidence counter per class other than the reported one. Per frame of evidence
// with class k and confidence >= min_confidence_q16:
//   * k == reported class: every counter decreases by 1 (not below 0);
//   * otherwise: counter[k] increases by 1, every other counter decreases by 1.
// A frame below min_confidence_q16 decreases every counter by 1. The reported class becomes
// k in the frame where counter[k] reaches threshold(reported, k):
//   clear -> rain or fog:  enter_frames
//   rain or fog -> clear:  leave_frames
//   rain <-> fog:          switch_frames
//   any -> not_assessable, not_assessable -> any:  enter_frames
// and all counters restart from 0. not_assessable frames (novelty_detector.hpp) are fed
// with full confidence: after enter_frames of them the status says NotAssessable, and
// leaving it needs enter_frames agreeing assessable frames, as a first class does.
//
// Latency (in frames of evidence). Counters are never negative, so when every frame after
// a change of the weather supports the new class k, the reported class changes at exactly
// the threshold(reported, k)-th such frame, whatever happened before. Each frame in between
// that does not support k (an outlier, a low-confidence frame) costs at most 2 frames (its
// own plus the one that cancels its decrement):
//   latency_frames <= threshold(reported, k) + 2 * non_supporting_frames.
// A burst of fewer than threshold frames of another class, or isolated single frames
// separated by at least one frame of the reported class, never change the class (needs a
// threshold >= 2). Frames to time: docs/can.md, "Hysteresis and latency".
//
// No heap, no floating point; O(1) per frame.
#pragma once

#include <array>
#include <cstdint>

#include "lidarwx/status.hpp"
#include "lidarwx/weather_model.hpp"

namespace lidarwx {

struct HysteresisConfig {
  std::uint8_t enter_frames = 3;    ///< clear -> rain or fog; 1..255
  std::uint8_t leave_frames = 30;   ///< rain or fog -> clear; 1..255
  std::uint8_t switch_frames = 10;  ///< rain <-> fog; 1..255
  /// Frames whose calibrated confidence is lower count as evidence for nothing. Q0.16.
  std::uint16_t min_confidence_q16 = 32768;  ///< 0.5
};

/// invalid_argument when a threshold is 0.
Status validate(const HysteresisConfig& config);

/// Frames of consistent evidence after which `from` changes to `to` (0 when from == to).
std::uint8_t hysteresis_threshold(const HysteresisConfig& config, WeatherClass from,
                                  WeatherClass to);

class WeatherHysteresis {
 public:
  /// Takes the config (must be valid) and restarts with no class and no evidence.
  void reset(const HysteresisConfig& config);
  /// Takes the config (must be valid) and restarts at `initial` with no evidence.
  void reset(const HysteresisConfig& config, WeatherClass initial);

  /// One frame of evidence. Returns true when the reported class changed (or was first
  /// established) with this frame.
  bool add_frame(WeatherClass cls, std::uint16_t confidence_q16);

  /// Whether a class has been established from evidence (or given to reset).
  bool has_class() const { return has_class_; }
  /// The reported class; clear (meaningless) while has_class() is false.
  WeatherClass reported() const { return reported_; }
  /// Evidence counter of a class (0 for the reported class, once there is one).
  std::uint8_t evidence(WeatherClass cls) const { return counters_[static_cast<std::size_t>(cls)]; }

 private:
  void decay_all_except(std::size_t keep);

  HysteresisConfig config_{};
  bool has_class_ = false;
  WeatherClass reported_ = WeatherClass::clear;
  std::array<std::uint8_t, kReportedClassCount> counters_{};
};

}  // namespace lidarwx
