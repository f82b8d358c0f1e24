// Per-sensor processing: raw UDP payloads in, one FrameResult (frame bookkeeping plus the
// kFeatureCount features of its ROI returns) per revolution out. Points are never stored: the ROI
// accumulator keeps integer moments only.
//
// Memory: sizeof(SensorPipeline) (3120 bytes on x86-64, see docs/performance.md), no heap.
// Time per datagram: O(384) returns, bounded; no clock reads, no blocking.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "lidarwx/features.hpp"
#include "lidarwx/isolated_returns.hpp"
#include "lidarwx/point_buffer.hpp"
#include "lidarwx/roi.hpp"
#include "lidarwx/sensor_detector.hpp"
#include "lidarwx/sensor_model.hpp"
#include "lidarwx/status.hpp"
#include "lidarwx/time_resolution.hpp"
#include "lidarwx/vlp16_decoder.hpp"

namespace lidarwx {

/// Upper bound of PipelineConfig::max_packets_per_frame; sizes the accumulator proof.
inline constexpr std::uint32_t kMaxPacketsPerFrameLimit = 1024;

struct PipelineConfig {
  SensorModel sensor = SensorModel::unknown;  ///< unknown = auto-detect (a help only)
  vlp16::ReturnModeSetting return_mode = vlp16::ReturnModeSetting::from_packet;
  DualCounting dual_counting = DualCounting::paper;
  RoiBox roi{};
  /// Velodyne azimuth where one frame ends and the next begins. 18000 = behind the
  /// vehicle, so the forward ROI is never split between two frames.
  std::uint16_t cut_azimuth_cdeg = 18000;
  /// A frame that reaches this many packets without a cut is closed as incomplete.
  std::uint16_t max_packets_per_frame = 512;
  /// Largest plausible azimuth step between consecutive blocks (1200 rpm: ~80 cdeg).
  std::uint16_t max_step_cdeg = 200;
};

/// invalid_argument with the reason left to the caller's documentation of each field.
Status validate(const PipelineConfig& config);

/// Data-fault counters: monotonic, saturating at UINT32_MAX.
struct DecodeCounters {
  std::uint32_t datagrams = 0;          ///< every call of process_datagram()
  std::uint32_t data_packets = 0;       ///< decoded into the current frame
  std::uint32_t position_packets = 0;   ///< 512-byte telemetry datagrams, ignored
  std::uint32_t wrong_size = 0;
  std::uint32_t bad_block_flag = 0;
  std::uint32_t bad_azimuth = 0;
  std::uint32_t unknown_return_mode = 0;
  std::uint32_t return_mode_mismatch = 0;
  std::uint32_t non_monotonic_azimuth = 0;
  std::uint32_t dual_pair_mismatch = 0;
  std::uint32_t bad_timestamp = 0;
  std::uint32_t timestamp_regressions = 0;  ///< duplicate or older packet, skipped
  std::uint32_t awaiting_detection = 0;     ///< skipped while the sensor model is undecided
  std::uint32_t unsupported_sensor = 0;     ///< skipped: detected or stamped as non-VLP-16
  std::uint32_t missing_packets = 0;        ///< inferred from timestamp gaps
  std::uint32_t frames = 0;
  std::uint32_t incomplete_frames = 0;
  std::uint32_t overlong_frames = 0;
  std::uint32_t points_refused = 0;         ///< caller's point buffer was full
  std::uint32_t timeline_resyncs = 0;       ///< sustained timestamp jumps: a new timeline begun
  std::uint32_t reordered_packets = 0;      ///< late packets accepted inside the reorder window
  std::uint32_t unknown_product = 0;        ///< data packets whose product byte names no sensor
  std::uint32_t bad_position_packet = 0;    ///< 512-byte datagrams not laid out as a position packet
};

struct FrameInfo {
  std::uint32_t index = 0;            ///< 0, 1, 2 ... in emission order
  std::int64_t start_time_us = 0;     ///< first packet, resolved against the host time
  std::int64_t end_time_us = 0;       ///< last packet
  std::uint32_t packets = 0;
  std::uint32_t missing_packets = 0;  ///< inferred from timestamp gaps inside the frame
  std::uint32_t coverage_cdeg = 0;    ///< azimuth swept without gaps, 0..36000
  bool begun_at_cut = false;          ///< false for the first, partial revolution
  bool ended_at_cut = false;          ///< false when flushed or forced
  bool overlong = false;              ///< closed by max_packets_per_frame
  bool complete = false;              ///< both cuts seen, full coverage, nothing missing
  SensorModel sensor = SensorModel::unknown;
  vlp16::ReturnMode return_mode = vlp16::ReturnMode::strongest;
};

struct FrameResult {
  FrameInfo info{};
  RoiMoments moments{};
  IsolatedReturnCounts isolated{};
  FeatureVector features{};
};

/// What one datagram did.
struct DatagramOutcome {
  vlp16::PacketCheck check = vlp16::PacketCheck::ok;  ///< ok also for position packets
  bool decoded = false;             ///< its returns went into a frame
  std::uint8_t frames_completed = 0;  ///< 0..2; read them with completed_frame(i)
  /// With a point buffer: index of its first point that belongs to the frame after the
  /// last completed one (equal to the number of points appended if none does).
  std::uint32_t first_point_of_next_frame = 0;
};

class SensorPipeline {
 public:
  SensorPipeline() = default;
  SensorPipeline(const SensorPipeline&) = delete;  // device-code-ok: deleted function
  SensorPipeline& operator=(const SensorPipeline&) = delete;  // device-code-ok: deleted function

  /// Applies a configuration and resets all state and counters.
  /// invalid_argument leaves the pipeline as it was. Time: O(360) (ROI prefilter table).
  Status configure(const PipelineConfig& config);

  /// Feeds one UDP payload received at host_time_us (or kNoHostTime). If `points` is
  /// given, every decoded return of the datagram is appended to it as a Point (slower:
  /// full geometry for every return; refused points are counted).
  /// Time: O(384). Never fails: faults are counted in counters().
  DatagramOutcome process_datagram(const std::uint8_t* data, std::size_t size,
                                   std::int64_t host_time_us,
                                   PointBufferBase* points = nullptr);

  /// Closes the current (partial) frame, e.g. at the end of a recording.
  /// Returns 1 if a frame was emitted (read it with completed_frame(0)), else 0.
  std::uint8_t flush();

  /// Frame i (0 or 1) completed by the last process_datagram() or flush() call.
  const FrameResult& completed_frame(std::uint8_t i) const { return completed_[i]; }

  /// Index of the frame that receives returns now (the next one to be emitted).
  std::uint32_t open_frame_index() const { return frame_open_ ? frame_.index : next_frame_index_; }

  const DecodeCounters& counters() const { return counters_; }
  const PipelineConfig& config() const { return config_; }
  SensorModel sensor() const { return sensor_; }

 private:
  struct PointVisitor;

  template <bool kDual>
  void accumulate_groups(const std::uint8_t* payload, const vlp16::PacketLayout& layout);
  void add_if_inside(std::uint32_t record, std::uint16_t distance_raw, std::uint8_t intensity,
                     std::uint16_t azimuth, std::uint16_t step, std::uint8_t echo);
  /// Frame cut and coverage, once per azimuth group (block, or block pair in dual mode):
  /// a group belongs to the frame its azimuth falls in.
  void on_group(std::uint16_t azimuth_cdeg);
  void start_frame(bool begun_at_cut);
  void finish_frame(bool ended_at_cut);
  SensorModel resolve_sensor(std::uint8_t product_byte, std::uint32_t timestamp_us,
                             std::uint32_t groups);
  bool account_timing(const vlp16::PacketLayout& layout);

  PipelineConfig config_{};
  const LaserGeometry* geometry_ = &kVlp16Geometry;
  RoiPrefilter prefilter_{};
  RoiAccumulator accumulator_{};
  IsolatedReturnCounter isolated_{};
  SensorDetector detector_{};
  SensorModel sensor_ = SensorModel::unknown;
  DecodeCounters counters_{};

  // Current frame.
  FrameInfo frame_{};
  bool frame_open_ = false;
  bool have_sequence_ = false;
  std::uint32_t previous_rel_cdeg_ = 0;  ///< azimuth of the last group relative to the cut
  bool have_packet_ = false;
  std::uint32_t previous_timestamp_us_ = 0;
  std::int64_t packet_time_us_ = 0;
  std::uint32_t next_frame_index_ = 0;

  // Output of the current call.
  std::array<FrameResult, 2> completed_{};
  std::uint8_t completed_count_ = 0;
  PointBufferBase* points_ = nullptr;
  std::uint32_t points_at_call_start_ = 0;
  std::uint32_t first_point_of_next_frame_ = 0;
};

}  // namespace lidarwx
