// The device's whole job in one non-blocking call: lidar datagrams in, weather status CAN
// frames out. An executive (timerfd loop on Linux, an RTOS task or timer interrupt on an
// ECU) calls step() periodically with its monotonic time; the task never reads a clock,
// never blocks, never allocates.
//
// One step():
//   1. polls at most max_datagrams_per_step datagrams from the PacketSource into the
//      SensorPipeline it owns (receive time + host_time_offset_us is the pipeline's host
//      time, used only for FrameInfo times; timeouts use the receive time itself);
//   2. classifies every frame the pipeline completes (quantize_features + classify) when
//      a usable model is loaded and the frame's sensor and return mode are the model's;
//      the StatusTracker takes complete frames (and whole revolutions within its loss
//      bound) as evidence, the others as bad input;
//   3. updates the tracker at `now` (sensor time-out, state);
//   4. when a status slot is due, encodes the status frame and the quantities frame (the
//      intervals of that status); when a diagnostics slot is
//      due, the next diagnostics page. Slots lie on an absolute grid started at the first
//      step: next_due += cycle, so the schedule does not drift with the step jitter; slots
//      lost because step() came late by more than a cycle are skipped and counted;
//   5. hands pending frames to the CanSink: status, quantities, diagnostics. busy: the
//      frame stays pending and is tried again next step (the frames after it wait); failed: dropped
//      and counted. A pending frame still unsent when its next slot comes is replaced by the fresh
//      one (counted as superseded; the receiver sees the alive counter skip one value).
// Work per step: O(max_datagrams_per_step * 384) returns plus at most three sends.
//
// Model: the task keeps a pointer to a ModelImage or a CompiledModel (the model lives in flash
// or in a static the caller owns and must outlive the task). No model, a model whose identity does
// not fit the configuration, or frames from another sensor or return mode than the model's: the
// state is MODEL_MISMATCH and frames are not classified.
#pragma once

#include <array>
#include <cstdint>

#include "lidarwx/can_frame.hpp"
#include "lidarwx/can_messages.hpp"
#include "lidarwx/cyclic_io.hpp"
#include "lidarwx/sensor_pipeline.hpp"
#include "lidarwx/status.hpp"
#include "lidarwx/vlp16_packet.hpp"
#include "lidarwx/weather_model.hpp"
#include "lidarwx/weather_status.hpp"

namespace lidarwx {

inline constexpr std::uint16_t kMaxDatagramsPerStepLimit = 1024;
/// DiagnosticCounters::model_check when no model is loaded (other values: ModelCheck).
inline constexpr std::uint8_t kModelCheckNoModel = 255;

/// Reorder window of the device task: a packet up to two slots late is decoded in order,
/// at 2.7 ms of latency (600 rpm single-return). PipelineConfig's own default is 0.
inline constexpr std::uint8_t kDeviceReorderDepth = 2;

/// PipelineConfig{} with the device task's reorder window.
constexpr PipelineConfig device_pipeline_config() {
  PipelineConfig config{};
  config.reorder_depth = kDeviceReorderDepth;
  return config;
}

struct CyclicTaskConfig {
  PipelineConfig pipeline = device_pipeline_config();
  StatusTrackerConfig tracker{};
  CanOutputConfig can{};
  /// Datagrams taken from the source per step, 1..kMaxDatagramsPerStepLimit. Size it for
  /// the packet rate times the step period with margin: a VLP-16 sends ~754 packets/s in
  /// single-return and ~1508 in dual mode, so 32 covers a 10 ms step twice over in dual.
  std::uint16_t max_datagrams_per_step = 32;
  /// Added to each receive time to form the pipeline's host time (e.g. wall clock minus
  /// monotonic clock). Affects FrameInfo times only.
  std::int64_t host_time_offset_us = 0;
  /// Frame-synchronous status (mixed transmission): the status frame goes out in the step
  /// that completes a frame or changes the system state, so its news waits for no timer
  /// slot, at most once per half cycle. After a frame end the timer waits 1.5 cycles (the
  /// next revolution comes first), otherwise it keeps the plain cycle: a silent sensor still
  /// gets a status every cycle. At 600 rpm and a 100 ms cycle this is one status per
  /// revolution, 100 ms apart. Off: a pure cyclic schedule on an absolute grid.
  bool send_status_at_frame_end = false;
  /// A packet held in the reorder window (PipelineConfig::reorder_depth) is decoded at the
  /// end of a step once it was received this long ago, without waiting for newer packets:
  /// its late partners would have come by then (a swap on a network is microseconds), and
  /// a pause or the end of the stream must not hold the last frame back. 0..1 s.
  MonotonicUs reorder_hold_us = 5000;
};

/// invalid_argument when any part is out of range.
Status validate(const CyclicTaskConfig& config);

/// What one step() did, with the ingest() calls since the previous step (counts saturate).
struct StepReport {
  std::uint16_t datagrams = 0;  ///< polled from the source or ingested
  std::uint16_t frames_completed = 0;
  std::uint16_t frames_classified = 0;
  std::uint8_t frames_sent = 0;            ///< status, quantities and diagnostics frames queued
  std::uint8_t send_busy = 0;              ///< sink busy: frame kept for the next step
  std::uint8_t send_failed = 0;            ///< sink failed: frame dropped
  bool datagram_budget_exhausted = false;  ///< stopped at max_datagrams_per_step
};

/// Monotonic, saturating.
struct TaskCounters {
  std::uint32_t steps = 0;
  std::uint32_t datagrams = 0;
  std::uint32_t frames = 0;
  std::uint32_t frames_classified = 0;
  std::uint32_t status_frames_sent = 0;
  std::uint32_t diagnostics_frames_sent = 0;
  std::uint32_t quantities_frames_sent = 0;
  std::uint32_t send_busy = 0;  ///< each busy answer; the frame is retried
  std::uint32_t send_failed = 0;
  std::uint32_t frames_superseded = 0;  ///< pending frames replaced before being sent
  std::uint32_t missed_slots = 0;       ///< slots skipped because step() came too late
  std::uint32_t datagram_budget_exhausted = 0;
  std::uint32_t deadline_misses = 0;        ///< reported by the executive
  std::uint32_t model_mismatch_frames = 0;  ///< frames of another sensor or return mode
};

/// Memory goal for the whole task, sizeof(CyclicTask): the pipeline plus the status
/// tracker, the CAN encoder, one datagram buffer and three pending frames; the model is
/// not in it (a pointer to flash). Checked at compile time in cyclic_task.cpp;
/// lidarwx_bench_pipeline prints the size.
inline constexpr std::size_t kCyclicTaskBudgetBytes = 12288;

/// Sees every frame the task completes, after its classification: quantized and decision
/// are null when no usable model classified it. The references live during the call only.
/// Must return at once and must not call the task.
using FrameObserver = void (*)(void* context, const FrameResult& frame,
                               const QuantizedFeatures* quantized, const WeatherDecision* decision);

class CyclicTask {
 public:
  CyclicTask() = default;
  CyclicTask(const CyclicTask&) = delete;             // device-code-ok: deleted function
  CyclicTask& operator=(const CyclicTask&) = delete;  // device-code-ok: deleted function

  /// Applies a configuration and a model with its identity (null: none), resets all
  /// state, counters and the schedule. invalid_argument leaves the task as it was (an
  /// unconfigured task does nothing in step()). A model that does not fit is no error
  /// here: the task runs and reports MODEL_MISMATCH; model_check() says why.
  Status configure(const CyclicTaskConfig& config, const ModelImage* model);
  /// The same with a model compiled into flash (a generated model header).
  Status configure(const CyclicTaskConfig& config, const CompiledModel* model);
  /// Without a model: MODEL_MISMATCH is reported.
  Status configure(const CyclicTaskConfig& config);

  StepReport step(MonotonicUs now, PacketSource& source, CanSink& sink);

  /// Pushes one datagram received at received_us (the executive's monotonic clock), for
  /// executives whose network driver hands datagrams over instead of being polled (the C
  /// API's lidarwx_task_feed): the same work as one datagram polled in step(), frames it
  /// completes classified at once. The next step() reports it and does the rest (time-outs,
  /// schedule, sending). Ignored by an unconfigured task.
  void ingest(const std::uint8_t* data, std::size_t size, MonotonicUs received_us);

  /// Sets (null: removes) the frame observer; configure() keeps it.
  void set_frame_observer(FrameObserver observer, void* context) {
    observer_ = observer;
    observer_context_ = context;
  }

  /// The executive tells the task it missed n deadlines (sent in the diagnostics).
  void note_deadline_miss(std::uint32_t n = 1);
  /// The owner reports (true) or clears (false) an internal fault: state FAULT.
  void set_fault(bool fault) { tracker_.set_fault(fault); }
  /// The owner reports which of its outputs are failing now (kOutputFault* bits): sent on
  /// the diagnostics faults page. The task does not act on them.
  void set_output_faults(std::uint8_t mask) { output_faults_ = mask; }

  bool configured() const { return configured_; }
  const WeatherStatus& status() const { return tracker_.status(); }
  const TaskCounters& counters() const { return counters_; }
  const DecodeCounters& decode_counters() const { return pipeline_.counters(); }
  /// ok when the model fits the configuration (and, at run time, the last frame's sensor
  /// and return mode); meaningless without a model (has_model() false).
  ModelCheck model_check() const { return model_check_; }
  bool has_model() const { return model_ != nullptr || compiled_ != nullptr; }
  /// What the next diagnostics frame would carry.
  DiagnosticCounters diagnostics() const;
  const CyclicTaskConfig& config() const { return config_; }

 private:
  void process(const std::uint8_t* data, std::size_t size, MonotonicUs received_us,
               StepReport& report);
  void handle_frame(const FrameResult& frame, StepReport& report);
  void schedule(MonotonicUs now, bool frame_ended);
  void send_pending(CanSink& sink, StepReport& report);
  bool model_usable_for(const FrameInfo& info);
  Status configure_with(const CyclicTaskConfig& config, const ModelImage* image,
                        const CompiledModel* compiled);
  // The loaded model's parts (has_model() must be true).
  const ModelIdentity& model_identity() const;
  std::uint8_t model_regression_heads() const;

  CyclicTaskConfig config_{};
  bool configured_ = false;
  // At most one of them: the model with every table, or a compiled one.
  const ModelImage* model_ = nullptr;
  const CompiledModel* compiled_ = nullptr;
  ModelCheck configured_model_check_ = ModelCheck::ok;
  ModelCheck model_check_ = ModelCheck::ok;

  SensorPipeline pipeline_{};
  StatusTracker tracker_{};
  CanMessageEncoder encoder_{};
  std::array<std::uint8_t, vlp16::kDataPacketSize> datagram_{};
  StepReport ingested_{};  ///< what ingest() did since the last step()

  bool schedule_started_ = false;
  MonotonicUs next_status_due_ = 0;
  MonotonicUs last_status_encoded_ = 0;
  SystemState last_status_state_ = SystemState::init;
  MonotonicUs next_diagnostics_due_ = 0;
  bool status_pending_ = false;
  bool diagnostics_pending_ = false;
  bool quantities_pending_ = false;
  CanFrame pending_status_{};
  CanFrame pending_quantities_{};
  CanFrame pending_diagnostics_{};

  std::uint32_t last_roi_points_ = 0;
  std::uint8_t last_saturated_features_ = 0;
  NoveltyResult last_novelty_{};  ///< of the last classified frame (diagnostics page 6)
  std::uint8_t output_faults_ = 0;
  TaskCounters counters_{};
  FrameObserver observer_ = nullptr;
  void* observer_context_ = nullptr;
};

}  // namespace lidarwx
