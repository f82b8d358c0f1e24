// Per-sensor processing: raw UDP payloads in, one FrameResult (frame bookkeeping plus the
// kFeatureCount features of its ROI returns) per revolution out. Points are never stored: the ROI
// accumulator keeps integer moments only.
//
// Timing (docs/frame-assembly.md): packets are put on a timeline by their sensor stamps.
// A duplicate or a stray old packet is skipped; a sustained jump (a sensor reboot, a time
// resync, a looped replay) begins a new timeline after kResyncPackets consistent packets;
// with a reorder window (PipelineConfig::reorder_depth > 0) a packet that comes a few slots
// late is put back in firing order before it is decoded.
//
// Memory: sizeof(SensorPipeline) (7,936 bytes on x86-64, 2,616 of them for the reorder window,
// 1,644 for the whole-revolution counts, 152 for the exact ROI test; docs/performance.md),
// no heap.
// Time per datagram: O(384) returns, bounded; no clock reads, no blocking.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "lidarwx/assert.hpp"
#include "lidarwx/decode_counter_list.h"
#include "lidarwx/features.hpp"
#include "lidarwx/isolated_returns.hpp"
#include "lidarwx/point_buffer.hpp"
#include "lidarwx/revolution_returns.hpp"
#include "lidarwx/roi.hpp"
#include "lidarwx/roi_return_test.hpp"
#include "lidarwx/sensor_detector.hpp"
#include "lidarwx/sensor_model.hpp"
#include "lidarwx/status.hpp"
#include "lidarwx/time_resolution.hpp"
#include "lidarwx/vlp16_decoder.hpp"

namespace lidarwx {

/// Upper bound of PipelineConfig::max_packets_per_frame; sizes the accumulator proof.
inline constexpr std::uint32_t kMaxPacketsPerFrameLimit = 1024;
/// Compile-time capacity of the reorder window: PipelineConfig::reorder_depth <= this.
inline constexpr std::uint8_t kMaxReorderDepth = 2;
/// Consecutive packets off the timeline, consistent with each other, that begin a new one.
inline constexpr std::uint8_t kResyncPackets = 3;
/// Consistent: each at most this many packet periods after the one before.
inline constexpr std::uint32_t kResyncMaxPeriods = 4;
/// Largest forward stamp gap still counted as lost packets (10 s, ~7,500 packets at 600
/// rpm); a longer jump forward is off the timeline, like any jump back.
inline constexpr std::uint32_t kMaxForwardGapUs = 10000000;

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
  /// Reorder window in packets, 0..kMaxReorderDepth (0 = off, in-order decoding at once).
  /// Each packet is held until `reorder_depth` newer ones have come, so one that arrives
  /// up to that many slots late is decoded in firing order. Latency: reorder_depth packet
  /// periods (1.33 ms each at 600 rpm single-return, 0.66 ms dual). 0 by default so that
  /// offline tools emit every frame from the same call as before; the device task
  /// (CyclicTaskConfig) uses kDeviceReorderDepth.
  std::uint8_t reorder_depth = 0;
};

/// invalid_argument with the reason left to the caller's documentation of each field.
Status validate(const PipelineConfig& config);

/// Data-fault counters: monotonic, saturating at UINT32_MAX.
/// One field per entry of decode_counter_list.h, in its order (the list documents them).
struct DecodeCounters {
#define LIDARWX_COUNTER_FIELD(name) std::uint32_t name = 0;
#define LIDARWX_CHECK_FIELD(name, text) std::uint32_t name = 0;
  LIDARWX_DECODE_COUNTERS(LIDARWX_COUNTER_FIELD, LIDARWX_CHECK_FIELD)
#undef LIDARWX_CHECK_FIELD
#undef LIDARWX_COUNTER_FIELD
};

/// Datagrams refused by a layout check, any reason (the sum of the check counters,
/// saturating): what the diagnostics and the CLI report as "malformed".
std::uint32_t malformed_datagrams(const DecodeCounters& counters);

struct FrameInfo {
  std::uint32_t index = 0;         ///< 0, 1, 2 ... in emission order
  std::int64_t start_time_us = 0;  ///< first packet, resolved against the host time
  std::int64_t end_time_us = 0;    ///< last packet
  std::uint32_t packets = 0;
  std::uint32_t missing_packets = 0;  ///< inferred from timestamp gaps inside the frame
  std::uint32_t coverage_cdeg = 0;    ///< azimuth swept without gaps, 0..36000
  bool begun_at_cut = false;          ///< false for the first, partial revolution
  /// Holds packets of two timelines (a resync happened inside it): never complete.
  bool spans_timelines = false;
  bool ended_at_cut = false;  ///< false when flushed or forced
  bool overlong = false;      ///< closed by max_packets_per_frame
  bool complete = false;      ///< both cuts seen, full coverage, nothing missing
  SensorModel sensor = SensorModel::unknown;
  vlp16::ReturnMode return_mode = vlp16::ReturnMode::strongest;
};

struct FrameResult {
  FrameInfo info{};
  RoiMoments moments{};
  IsolatedReturnCounts isolated{};
  RevolutionSummary revolution{};  ///< every firing of the revolution, not only the ROI's
  FeatureVector features{};
};

/// What one datagram did.
struct [[nodiscard]] DatagramOutcome {
  vlp16::PacketCheck check = vlp16::PacketCheck::ok;  ///< ok also for position packets
  /// A data packet the sensor sent now: on the timeline (decoded or held) or counted
  /// towards a new one. False for duplicates and for anything not a usable data packet.
  bool arrived = false;
  /// A packet's returns went into a frame: this datagram's, or with a reorder window the
  /// held packet it released (points, if given, are that packet's).
  bool decoded = false;
  std::uint8_t frames_completed = 0;  ///< 0..2; read them with completed_frame(i)
  /// With a point buffer: index of its first point that belongs to the frame after the
  /// last completed one (equal to the number of points appended if none does).
  std::uint32_t first_point_of_next_frame = 0;
};

/// Memory goal for one sensor's whole state, sizeof(SensorPipeline) (no heap, no statics):
/// checked at compile time in sensor_pipeline.cpp; lidarwx_bench_pipeline prints the size.
inline constexpr std::size_t kSensorPipelineBudgetBytes = 16384;

class SensorPipeline {
 public:
  SensorPipeline() = default;
  SensorPipeline(const SensorPipeline&) = delete;             // device-code-ok: deleted function
  SensorPipeline& operator=(const SensorPipeline&) = delete;  // device-code-ok: deleted function

  /// Applies a configuration and resets all state and counters.
  /// invalid_argument leaves the pipeline as it was. Time: O(360) (ROI prefilter table).
  Status configure(const PipelineConfig& config);

  /// Feeds one UDP payload received at host_time_us (or kNoHostTime). If `points` is
  /// given, every decoded return of the datagram is appended to it as a Point (slower:
  /// full geometry for every return; refused points are counted).
  /// Time: O(384). Never fails: faults are counted in counters().
  DatagramOutcome process_datagram(const std::uint8_t* data, std::size_t size,
                                   std::int64_t host_time_us, PointBufferBase* points = nullptr);

  /// End of stream: decodes the packets held in the reorder window, then closes the open
  /// (partial) frame and forgets the timeline. Returns the frames it completed, 0..2 (read
  /// them with completed_frame(i)); call it until it returns 0. Without a reorder window
  /// the first call returns 0 or 1 and the second 0.
  std::uint8_t flush();

  /// For a caller with a clock: decodes the packets held in the reorder window that were
  /// received before `received_before_us` (the host time process_datagram() was given),
  /// oldest first, until one completes a frame, so a pause or the end of the stream does
  /// not hold the last packets back. Returns the frames completed, 0..2; call it until it
  /// returns 0. Without a reorder window it returns 0. Time: O(reorder_depth) packets.
  std::uint8_t release_held(std::int64_t received_before_us);

  /// Frame i (0 or 1) completed by the last process_datagram(), release_held() or flush().
  /// i < the count returned by the last call (asserted; out of range reads the last slot).
  const FrameResult& completed_frame(std::uint8_t i) const {
    LIDARWX_ASSERT(i < completed_count_);
    return completed_[i < completed_.size() ? i : completed_.size() - 1U];
  }

  /// Index of the frame that receives returns now (the next one to be emitted).
  std::uint32_t open_frame_index() const { return frame_open_ ? frame_.index : next_frame_index_; }

  const DecodeCounters& counters() const { return counters_; }
  const PipelineConfig& config() const { return config_; }
  SensorModel sensor() const { return sensor_; }

 private:
  struct PointVisitor;

  template <bool kDual>
  void accumulate_groups(const std::uint8_t* payload, const vlp16::PacketLayout& layout);
  template <std::uint8_t kEcho>
  void add_if_inside(std::uint32_t record, std::uint16_t distance_raw, std::uint8_t intensity,
                     std::uint16_t azimuth, std::uint16_t step);
  /// Frame cut and coverage, once per azimuth group (block, or block pair in dual mode):
  /// a group belongs to the frame its azimuth falls in.
  void on_group(std::uint16_t azimuth_cdeg);
  void start_frame(bool begun_at_cut);
  void finish_frame(bool ended_at_cut);
  SensorModel resolve_sensor(std::uint8_t product_byte, std::uint32_t timestamp_us,
                             std::uint32_t groups);
  enum class Arrival : std::uint8_t { accept, candidate, duplicate };
  /// Puts a checked packet on the timeline, or counts it off it (may begin a new timeline).
  Arrival place_on_timeline(const vlp16::PacketLayout& layout);
  bool consistent_candidate(const vlp16::PacketLayout& layout) const;
  bool held_duplicate(std::uint32_t timestamp_us) const;
  /// Decodes now (no window) or holds the packet, releasing the oldest when the window is full.
  void admit(const std::uint8_t* data, const vlp16::PacketLayout& layout,
             std::int64_t host_time_us);
  void release_oldest_held();
  void decode(const std::uint8_t* data, const vlp16::PacketLayout& layout,
              std::int64_t host_time_us, std::uint32_t timeline);
  void count_missing(const vlp16::PacketLayout& layout);

  /// A packet held in the reorder window, with what decoding it needs.
  struct HeldPacket {
    std::array<std::uint8_t, vlp16::kDataPacketSize> bytes;
    vlp16::PacketLayout layout;
    std::int64_t host_time_us;
    std::uint32_t timeline;
  };

  PipelineConfig config_{};
  const LaserGeometry* geometry_ = &kVlp16Geometry;
  RoiPrefilter prefilter_{};
  RoiReturnTest roi_test_{};
  RoiAccumulator accumulator_{};
  IsolatedReturnCounter isolated_{};
  RevolutionReturns revolution_{};
  SensorDetector detector_{};
  SensorModel sensor_ = SensorModel::unknown;
  DecodeCounters counters_{};

  // Current frame.
  FrameInfo frame_{};
  bool frame_open_ = false;
  bool have_sequence_ = false;
  std::uint32_t previous_rel_cdeg_ = 0;      ///< azimuth of the last group relative to the cut
  bool have_packet_ = false;                 ///< previous_timestamp_us_ is set (decode side)
  std::uint32_t previous_timestamp_us_ = 0;  ///< last decoded packet
  std::uint32_t decoded_timeline_ = 0;       ///< timeline of the last decoded packet
  std::int64_t packet_time_us_ = 0;
  std::uint32_t next_frame_index_ = 0;

  // Timeline of arriving packets. Stamps in (floor_us_, newest_us_ + kMaxForwardGapUs]
  // are on it; anything else is off it and may be the start of a new one.
  bool have_timeline_ = false;
  std::uint32_t timeline_ = 0;      ///< incremented at each resync; orders the window
  std::uint32_t newest_us_ = 0;     ///< newest stamp accepted on the timeline
  std::uint32_t floor_us_ = 0;      ///< newest stamp decoded (or skipped) on it
  std::uint8_t candidates_ = 0;     ///< consecutive consistent packets off the timeline
  std::uint32_t candidate_us_ = 0;  ///< stamp of the last of them

  // Reorder window: held_order_[0..held_count_) index held_, oldest (timeline, stamp) first.
  std::array<HeldPacket, kMaxReorderDepth> held_{};
  std::array<std::uint8_t, kMaxReorderDepth> held_order_{};
  std::uint8_t held_count_ = 0;
  bool decoded_now_ = false;   ///< a packet was decoded in this call
  bool seam_pending_ = false;  ///< a fresh timeline began; its first group not yet placed

  // Output of the current call.
  std::array<FrameResult, 2> completed_{};
  std::uint8_t completed_count_ = 0;
  PointBufferBase* points_ = nullptr;
  std::uint32_t points_at_call_start_ = 0;
  std::uint32_t first_point_of_next_frame_ = 0;
};

}  // namespace lidarwx
