// The weather status a vehicle receives, and the tracker that derives it from the frames of
// one sensor: the hysteresis on the class (weather_hysteresis.hpp), smoothed confidence,
// MOR and rain rate (exponential_smoother.hpp), and the system state machine below.
//
// Frames of evidence: classified frames that are complete, or that are one whole revolution
// (both cuts seen, not overlong) with at most evidence_max_loss_permille of their packets
// missing and of their azimuth uncovered (0: complete frames only). A frame that loses a
// packet or two still sees nearly all of the ROI; beyond the bound the counts the model
// uses are short by the lost packets, so such a frame is bad input, not evidence.
//
// System states, in priority order (the first that applies is reported):
//
//   FAULT           set_fault(true) by the owner (e.g. configuration rejected, internal
//                   error). Left only with set_fault(false).
//   MODEL_MISMATCH  no usable model: none loaded, rejected by its identity check, or the
//                   stream's sensor or return mode differs from the model's
//                   (set_model(false, ...)). Frames are not classified.
//   SENSOR_TIMEOUT  no data packet for sensor_timeout_us: now - last packet receive time
//                   >= sensor_timeout_us (from the first update() when no packet came yet).
//                   When the packets resume, the first frame that closes began before the
//                   outage and is ignored unless complete; the state stays until a frame of
//                   evidence or until the frames since the resume are degraded input (as
//                   below), whichever comes first.
//   DEGRADED_INPUT  in the last quality_window_frames frames, at least
//                   degraded_incomplete_frames were incomplete, or the packet loss
//                   (missing / (received + missing)) exceeded degraded_loss_permille.
//                   Also before the first class: bad input is reported as such at once.
//   INIT            no class established yet (the hysteresis needs enter_frames frames of
//                   evidence that agree, see weather_hysteresis.hpp), input not degraded.
//   VALID           otherwise.
//
// Transitions (configure() starts in INIT):
//   INIT            -> VALID           enter_frames frames of evidence agree: a class
//   INIT, VALID     -> DEGRADED_INPUT  the window quality is bad (with or without a class)
//   DEGRADED_INPUT  -> VALID | INIT    the window quality is good again, with | without a class
//   any of these    -> SENSOR_TIMEOUT  no packet for sensor_timeout_us
//   SENSOR_TIMEOUT  -> VALID | INIT    packets resume, a frame of evidence, with | without a class
//   SENSOR_TIMEOUT  -> DEGRADED_INPUT  packets resume, the frames since are degraded input
//   MODEL_MISMATCH and FAULT override all of them while their condition holds.
//
// `valid` is true in VALID, and in DEGRADED_INPUT once a class has been established: the
// weather fields then come from enter_frames frames of evidence at least. DEGRADED_INPUT
// before the first class (e.g. packet loss from the start) has `valid` false: the weather
// is not known. In DEGRADED_INPUT the fields may be held from older frames (also from
// before a sensor time-out); the class is kept across a time-out.
//
// Not assessable. A frame of evidence whose decision is not assessable (novelty_detector.hpp)
// counts for the hysteresis' not_assessable candidate only. After enter_frames of them the
// reported weather is WeatherClass::not_assessable: the state stays VALID (or whatever else
// applies), `valid` is false, confidence, MOR and rain rate are not available. Leaving it
// needs enter_frames agreeing assessable frames of one class.
//
// Weather fields. No class until the hysteresis has established one (clear included).
// Then the class follows the hysteresis. The confidence is
// the smoothed calibrated probability of the reported class over the frames of evidence
// (restarted at every class change). MOR (fog) and rain rate (rain) are smoothed over the
// frames classified as that class with a regression head, restarted when the reported
// class changes to it, and reported only while it is the reported class, the status is
// valid and the model has the head. Their 10th..90th percentile intervals are smoothed the
// same way and reported with them when the model has kHeadIntervals.
//
// No heap, no floating point, no clock: times are the caller's MonotonicUs. O(window) per
// frame, O(1) per packet and per update().
#pragma once

#include <array>
#include <cstdint>

#include "lidarwx/cyclic_io.hpp"
#include "lidarwx/exponential_smoother.hpp"
#include "lidarwx/sensor_pipeline.hpp"
#include "lidarwx/status.hpp"
#include "lidarwx/weather_hysteresis.hpp"
#include "lidarwx/weather_model.hpp"

namespace lidarwx {

enum class SystemState : std::uint8_t {
  init = 0,
  valid = 1,
  degraded_input = 2,
  sensor_timeout = 3,
  model_mismatch = 4,
  fault = 5,
};
const char* to_string(SystemState state);

inline constexpr std::uint8_t kMaxQualityWindowFrames = 16;

struct StatusTrackerConfig {
  HysteresisConfig hysteresis{};
  std::uint8_t smoothing_shift = 2;             ///< alpha = 2^-shift; 0..kMaxSmoothingShift
  MonotonicUs sensor_timeout_us = 500000;       ///< 5 revolutions at 600 rpm; > 0
  std::uint8_t quality_window_frames = 8;       ///< 1..kMaxQualityWindowFrames
  std::uint8_t degraded_incomplete_frames = 2;  ///< 1..quality_window_frames
  std::uint16_t degraded_loss_permille = 50;    ///< 0..999
  /// An incomplete whole revolution is still evidence when at most this permille of its
  /// packets is missing and of its azimuth is uncovered. 0..999; 0: complete frames only.
  /// 20 at 600 rpm: one lost packet per revolution in single-return mode (1 of 76, a
  /// 5.2 deg gap: 14 permille), two in dual mode (2 of 151, 14 permille); docs/can.md.
  std::uint16_t evidence_max_loss_permille = 20;
};

/// invalid_argument when a field is out of its documented range.
Status validate(const StatusTrackerConfig& config);

struct WeatherStatus {
  SystemState state = SystemState::init;
  bool valid =
      false;  ///< a class (not not_assessable) is established, state valid or degraded_input
  /// The reported weather is not_assessable, state valid or degraded_input (valid false).
  bool not_assessable = false;
  WeatherClass weather = WeatherClass::clear;  ///< meaningful only when valid or not_assessable
  std::uint16_t confidence_q16 = 0;            ///< smoothed probability of `weather`, Q0.16
  bool mor_available = false;                  ///< valid, fog, and the model has a MOR head
  std::int32_t mor_m = 0;                      ///< smoothed MOR; 0 when not available
  bool rain_rate_available = false;            ///< valid, rain, and the model has a rain head
  std::uint16_t rain_rate_q8 = 0;              ///< smoothed mm/h in Q8.8; 0 when not available
  /// 10th..90th percentile intervals: available with their point value when the model has
  /// kHeadIntervals; smoothed like it (low <= point <= high); 0 when not available.
  bool mor_interval_available = false;
  std::int32_t mor_low_m = 0;
  std::int32_t mor_high_m = 0;
  bool rain_interval_available = false;
  std::uint16_t rain_low_q8 = 0;
  std::uint16_t rain_high_q8 = 0;
  std::uint16_t loss_permille = 0;          ///< packet loss over the quality window
  std::uint8_t incomplete_in_window = 0;    ///< incomplete frames in the quality window
  std::uint32_t evidence_frames = 0;        ///< classified frames of evidence, saturating
  std::uint32_t not_assessable_frames = 0;  ///< of them not assessable, saturating
};

class StatusTracker {
 public:
  /// invalid_argument leaves the tracker as it was. Otherwise restarts in INIT.
  Status configure(const StatusTrackerConfig& config);

  /// Whether frames can be classified, and which regression heads the model has
  /// (kHeadLog2Mor | kHeadRainRate): MOR and rain rate are reported only with their head.
  void set_model(bool available, std::uint8_t regression_heads);
  void set_fault(bool fault);

  /// A data packet arrived at receive_time_us.
  void note_packet(MonotonicUs receive_time_us);

  /// A frame closed by the pipeline, with its classification (null: not classified).
  /// Frames of evidence (above) with a decision feed the hysteresis; every frame enters the
  /// quality window except the first, partial revolution of the stream, the frame a new
  /// timeline began in (FrameInfo::spans_timelines) and the frame that spans a time-out.
  void note_frame(const FrameInfo& info, const WeatherDecision* decision);

  /// Re-evaluates the time-out and the state at `now`. Call once per cycle.
  void update(MonotonicUs now);

  const WeatherStatus& status() const { return status_; }
  const WeatherHysteresis& hysteresis() const { return hysteresis_; }

 private:
  struct WindowEntry {
    std::uint16_t packets = 0;
    std::uint16_t missing = 0;
    bool complete = false;
  };
  bool is_evidence(const FrameInfo& info) const;
  bool window_degraded() const;
  void add_evidence(const WeatherDecision& decision);
  void refresh_window_summary();
  void refresh_weather_fields();
  void refresh_state();

  StatusTrackerConfig config_{};
  WeatherHysteresis hysteresis_{};
  ExponentialSmoother confidence_{};
  ExponentialSmoother mor_{};
  ExponentialSmoother rain_rate_{};
  ExponentialSmoother mor_low_{};
  ExponentialSmoother mor_high_{};
  ExponentialSmoother rain_low_{};
  ExponentialSmoother rain_high_{};
  std::array<WindowEntry, kMaxQualityWindowFrames> window_{};
  std::uint8_t window_next_ = 0;
  std::uint8_t window_used_ = 0;
  bool started_ = false;
  bool have_packet_ = false;
  MonotonicUs last_packet_us_ = 0;
  bool timed_out_ = false;
  bool recovering_ = false;
  bool skip_spanning_frame_ = false;
  bool model_available_ = true;
  std::uint8_t regression_heads_ = 0;
  bool fault_ = false;
  WeatherStatus status_{};
};

}  // namespace lidarwx
