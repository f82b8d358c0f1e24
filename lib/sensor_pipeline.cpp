#include "lidarwx/sensor_pipeline.hpp"

#include "lidarwx/assert.hpp"
#include "lidarwx/fixed_point.hpp"

namespace lidarwx {

using vlp16::PacketCheck;
using vlp16::ReturnMode;

namespace {

constexpr std::uint32_t kHalfTurnCdeg = kFullTurnCdeg / 2;

// The accumulators' overflow bounds (roi.hpp, isolated_returns.hpp): a frame holds fewer
// than 2^19 samples, and 2^19 squares of a coordinate of at most 131,082 mm (the 16-bit
// range in mm plus the largest vertical offset) stay far below 2^63.
constexpr std::uint64_t kMaxSamplesPerFrame =
    std::uint64_t{kMaxPacketsPerFrameLimit} * vlp16::kMaxReturnsPerPacket;
static_assert(kMaxSamplesPerFrame < (std::uint64_t{1} << 19U), "sample count bound");
static_assert((std::uint64_t{1} << 19U) * 131082U * 131082U < (std::uint64_t{1} << 54U),
              "moment sum bound");
constexpr std::uint32_t kMaxStepLimitCdeg = RoiPrefilter::kMaxSpreadCdeg;

void count_check(DecodeCounters& c, PacketCheck check) {
  switch (check) {
    case PacketCheck::ok: break;
#define LIDARWX_IGNORE(name)
#define LIDARWX_COUNT_CHECK(name, text) \
  case PacketCheck::name: count_up(c.name); break;
      LIDARWX_DECODE_COUNTERS(LIDARWX_IGNORE, LIDARWX_COUNT_CHECK)
#undef LIDARWX_COUNT_CHECK
#undef LIDARWX_IGNORE
  }
}

constexpr std::int64_t kHourUs = vlp16::kMicrosecondsPerHour;

// Microseconds from stamp b to stamp a, in (-30 min, +30 min]: stamps wrap at the hour.
// Both stamps are below one hour (check_data_packet), so no division is needed.
std::int64_t stamp_diff_us(std::uint32_t a, std::uint32_t b) {
  const std::int64_t d = std::int64_t{a} - std::int64_t{b};
  if (d > kHourUs / 2) {
    return d - kHourUs;
  }
  return d <= -kHourUs / 2 ? d + kHourUs : d;
}

// Order of the reorder window: timeline first (a newer timeline comes after every packet of
// an older one, so a looped replay is never "reordered"), then the stamp.
bool precedes(std::uint32_t timeline_a, std::uint32_t stamp_a, std::uint32_t timeline_b,
              std::uint32_t stamp_b) {
  if (timeline_a != timeline_b) {
    return static_cast<std::int32_t>(timeline_a - timeline_b) < 0;
  }
  return stamp_diff_us(stamp_a, stamp_b) < 0;
}

}  // namespace

std::uint32_t malformed_datagrams(const DecodeCounters& c) {
  std::uint32_t sum = 0;
#define LIDARWX_IGNORE(name)
#define LIDARWX_ADD_CHECK(name, text) add_saturating(sum, c.name);
  LIDARWX_DECODE_COUNTERS(LIDARWX_IGNORE, LIDARWX_ADD_CHECK)
#undef LIDARWX_ADD_CHECK
#undef LIDARWX_IGNORE
  return sum;
}

Status validate(const PipelineConfig& c) {
  if (c.sensor == SensorModel::hdl32e || c.sensor == SensorModel::unsupported) {
    return Status::unsupported;
  }
  if (c.cut_azimuth_cdeg >= kFullTurnCdeg || c.max_packets_per_frame == 0U ||
      c.max_packets_per_frame > kMaxPacketsPerFrameLimit || c.max_step_cdeg == 0U ||
      c.max_step_cdeg > kMaxStepLimitCdeg) {
    return Status::invalid_argument;
  }
  if (c.return_mode > vlp16::ReturnModeSetting::dual || c.dual_counting > DualCounting::distinct ||
      c.reorder_depth > kMaxReorderDepth) {
    return Status::invalid_argument;
  }
  return validate(c.roi);
}

Status SensorPipeline::configure(const PipelineConfig& config) {
  const Status status = validate(config);
  if (status != Status::ok) {
    return status;
  }
  config_ = config;
  sensor_ = config.sensor;
  geometry_ = sensor_ == SensorModel::unknown ? &kVlp16Geometry : laser_geometry(sensor_);
  prefilter_.configure(config_.roi, *geometry_);
  roi_test_.configure(config_.roi, *geometry_);
  accumulator_.reset();
  isolated_.reset();
  revolution_.configure(*geometry_);
  detector_.reset();
  counters_ = DecodeCounters{};
  frame_ = FrameInfo{};
  frame_open_ = false;
  have_sequence_ = false;
  previous_rel_cdeg_ = 0;
  have_packet_ = false;
  previous_timestamp_us_ = 0;
  decoded_timeline_ = 0;
  packet_time_us_ = 0;
  next_frame_index_ = 0;
  have_timeline_ = false;
  timeline_ = 0;
  newest_us_ = 0;
  floor_us_ = 0;
  candidates_ = 0;
  candidate_us_ = 0;
  for (std::uint8_t i = 0; i < kMaxReorderDepth; ++i) {
    held_order_[i] = i;
  }
  held_count_ = 0;
  seam_pending_ = false;
  completed_count_ = 0;
  return Status::ok;
}

// Visitor for the slow path with a point buffer: full geometry for every return.
struct SensorPipeline::PointVisitor {
  SensorPipeline& self;
  const std::uint8_t* payload;
  bool dual;
  std::uint16_t azimuth = 0;
  std::uint16_t step = 0;
  std::uint32_t group = 0;

  void begin_group(std::uint16_t group_azimuth, std::uint16_t group_step) {
    azimuth = group_azimuth;
    step = group_step;
    self.on_group(group_azimuth);
    self.revolution_.add_group(vlp16::record_at(payload, dual ? 2U * group : group, 0), dual);
    group += 1U;
  }

  void begin_sequence(std::uint16_t) {}

  void on_return(std::uint32_t record, std::uint16_t distance_raw, std::uint8_t intensity,
                 std::uint8_t echo) {
    const Point p = vlp16::make_point(*self.geometry_, record & 15U, distance_raw, intensity,
                                      vlp16::interpolate_azimuth(azimuth, step, record), echo);
    if (self.points_->push(p) != Status::ok) {
      count_up(self.counters_.points_refused);
    }
    if (self.config_.roi.contains(p)) {
      self.accumulator_.add(p);
      self.isolated_.add(p);
    }
  }
};

// Out of line: the unrolled loops call it from 96 places, and only for the records the
// prefilter lets through. The echo is a template parameter, so each clone knows its
// accumulator group and isolation set.
template <std::uint8_t kEcho>
[[gnu::noinline]] void SensorPipeline::add_if_inside(std::uint32_t record,
                                                     std::uint16_t distance_raw,
                                                     std::uint8_t intensity, std::uint16_t azimuth,
                                                     std::uint16_t step) {
  Point p{};
  if (roi_test_.inside(record & 15U, distance_raw, intensity,
                       vlp16::interpolate_azimuth(azimuth, step, record), kEcho, p)) {
    accumulator_.add_echo<kEcho>(p);
    isolated_.add_echo<kEcho>(p);
  }
}

// The hot path without a point buffer: the same traversal and dual-return rule as
// vlp16::walk_returns, specialised so that each record is read once for both the
// whole-revolution counts and the ROI, and a record the prefilter rejects costs a
// comparison (a dual pair: one comparison of the two distances' minimum). The 16 records
// of a firing sequence are unrolled (all 32 of a group cost 2.6 KB more Cortex-M7 flash
// for no measurable gain); the mode is a template parameter, not a test per record.
template <bool kDual>
void SensorPipeline::accumulate_groups(const std::uint8_t* payload,
                                       const vlp16::PacketLayout& layout) {
  for (std::uint32_t g = 0; g < layout.groups; ++g) {
    const std::uint16_t az = layout.azimuth[g];
    const std::uint16_t step = layout.step[g];
    on_group(az);
    const std::uint16_t max_raw = prefilter_.max_distance_raw(az);
    const std::size_t first_block = kDual ? 2U * g : g;
    const std::uint8_t* rec = vlp16::record_at(payload, first_block, 0);
    revolution_.begin_group();
    for (std::uint32_t first = 0; first < vlp16::kRecordsPerBlock; first += vlp16::kLasers) {
#pragma GCC unroll 16
      for (std::uint32_t laser = 0; laser < vlp16::kLasers; ++laser, rec += vlp16::kRecordSize) {
        const std::uint32_t k = first + laser;
        const std::uint16_t d = vlp16::read_u16(rec);
        const auto d_out = static_cast<std::uint16_t>(d - 1U);  // 0 wraps to 65535
        if constexpr (!kDual) {
          revolution_.add_firing(laser, d, rec[2]);
          if (d_out < max_raw) {
            add_if_inside<kEcho1>(k, d, rec[2], az, step);
          }
        } else {
          const std::uint8_t* strongest = rec + vlp16::kBlockSize;
          const std::uint16_t ds = vlp16::read_u16(strongest);
          const auto ds_out = static_cast<std::uint16_t>(ds - 1U);
          // The firing's strongest return, or its last if it has no strongest.
          const bool use_last = ds == 0U;
          revolution_.add_firing(laser, use_last ? d : ds, use_last ? rec[2] : strongest[2]);
          if ((d_out < ds_out ? d_out : ds_out) >= max_raw) {
            continue;  // neither return can lie in the ROI
          }
          if (ds == d) {
            add_if_inside<kEchoBoth>(k, d, strongest[2], az, step);
            continue;
          }
          if (ds_out < max_raw) {
            add_if_inside<kEcho1>(k, ds, strongest[2], az, step);
          }
          if (d_out < max_raw) {
            add_if_inside<kEcho2>(k, d, rec[2], az, step);
          }
        }
      }
    }
  }
}

SensorModel SensorPipeline::resolve_sensor(std::uint8_t product_byte, std::uint32_t timestamp_us,
                                           std::uint32_t groups) {
  if (config_.sensor != SensorModel::unknown) {
    return config_.sensor;
  }
  const SensorModel detected = detector_.observe(product_byte, timestamp_us, groups);
  if (detected != sensor_ && laser_geometry(detected) != nullptr) {
    // First decision: adopt the model's geometry (O(360), once per stream).
    geometry_ = laser_geometry(detected);
    prefilter_.configure(config_.roi, *geometry_);
    roi_test_.configure(config_.roi, *geometry_);
    revolution_.configure(*geometry_);
  }
  sensor_ = detected;
  return detected;
}

bool SensorPipeline::consistent_candidate(const vlp16::PacketLayout& layout) const {
  if (candidates_ == 0U) {
    return false;
  }
  const std::int64_t dt_us = stamp_diff_us(layout.timestamp_us, candidate_us_);
  const std::int64_t limit_ns =
      std::int64_t{kResyncMaxPeriods} * layout.groups * std::int64_t{vlp16::kBlockNs};
  return dt_us > 0 && dt_us * 1000 <= limit_ns;
}

bool SensorPipeline::held_duplicate(std::uint32_t timestamp_us) const {
  for (std::uint8_t i = 0; i < held_count_; ++i) {
    const HeldPacket& h = held_[held_order_[i]];
    if (h.timeline == timeline_ && h.layout.timestamp_us == timestamp_us) {
      return true;
    }
  }
  return false;
}

SensorPipeline::Arrival SensorPipeline::place_on_timeline(const vlp16::PacketLayout& layout) {
  const std::uint32_t t = layout.timestamp_us;
  if (!have_timeline_) {
    have_timeline_ = true;
    newest_us_ = t;
    floor_us_ = static_cast<std::uint32_t>((std::int64_t{t} + kHourUs - 1) % kHourUs);
    candidates_ = 0;
    return Arrival::accept;
  }
  const std::int64_t past_floor = stamp_diff_us(t, floor_us_);
  const std::int64_t past_newest = stamp_diff_us(t, newest_us_);
  if (past_floor > 0 && past_newest <= std::int64_t{kMaxForwardGapUs}) {
    if (past_newest == 0 || held_duplicate(t)) {
      count_up(counters_.timestamp_regressions);
      return Arrival::duplicate;
    }
    if (past_newest < 0) {
      count_up(counters_.reordered_packets);  // inside the window: put back in order
    } else {
      newest_us_ = t;
    }
    candidates_ = 0;
    return Arrival::accept;
  }
  // Off the timeline: a duplicate, a stray old or far-future packet, or a new timeline.
  if (past_floor == 0 || (candidates_ > 0U && t == candidate_us_)) {
    count_up(counters_.timestamp_regressions);
    return Arrival::duplicate;
  }
  const std::uint32_t previous_candidate_us = candidate_us_;
  candidates_ = consistent_candidate(layout) ? static_cast<std::uint8_t>(candidates_ + 1U) : 1U;
  candidate_us_ = t;
  if (candidates_ < kResyncPackets) {
    count_up(counters_.timestamp_regressions);
    return Arrival::candidate;
  }
  // Sustained: begin a new timeline at this packet (its candidates stay skipped).
  count_up(counters_.timeline_resyncs);
  timeline_ += 1U;
  newest_us_ = t;
  floor_us_ = previous_candidate_us;
  candidates_ = 0;
  return Arrival::accept;
}

void SensorPipeline::admit(const std::uint8_t* data, const vlp16::PacketLayout& layout,
                           std::int64_t host_time_us) {
  const std::uint8_t depth = config_.reorder_depth;
  if (depth == 0U) {
    decode(data, layout, host_time_us, timeline_);
    return;
  }
  if (held_count_ == depth) {
    const HeldPacket& oldest = held_[held_order_[0]];
    if (precedes(timeline_, layout.timestamp_us, oldest.timeline, oldest.layout.timestamp_us)) {
      decode(data, layout, host_time_us, timeline_);  // it would be released at once
      return;
    }
    release_oldest_held();
  }
  const std::uint8_t slot = held_order_[held_count_];
  HeldPacket& h = held_[slot];
  for (std::size_t i = 0; i < vlp16::kDataPacketSize; ++i) {
    h.bytes[i] = data[i];
  }
  h.layout = layout;
  h.host_time_us = host_time_us;
  h.timeline = timeline_;
  std::uint8_t pos = held_count_;
  while (pos > 0U) {
    const HeldPacket& before = held_[held_order_[pos - 1U]];
    if (!precedes(h.timeline, layout.timestamp_us, before.timeline, before.layout.timestamp_us)) {
      break;
    }
    held_order_[pos] = held_order_[pos - 1U];
    --pos;
  }
  held_order_[pos] = slot;
  held_count_ = static_cast<std::uint8_t>(held_count_ + 1U);
}

void SensorPipeline::release_oldest_held() {
  const std::uint8_t slot = held_order_[0];
  for (std::uint8_t i = 1; i < held_count_; ++i) {
    held_order_[i - 1U] = held_order_[i];
  }
  held_count_ = static_cast<std::uint8_t>(held_count_ - 1U);
  held_order_[held_count_] = slot;  // the slot is reusable once decoded
  const HeldPacket& h = held_[slot];
  decode(h.bytes.data(), h.layout, h.host_time_us, h.timeline);
}

void SensorPipeline::count_missing(const vlp16::PacketLayout& layout) {
  if (have_packet_) {
    const std::int64_t dt_us = stamp_diff_us(layout.timestamp_us, previous_timestamp_us_);
    const std::uint64_t expected_ns = std::uint64_t{layout.groups} * vlp16::kBlockNs;
    const std::uint64_t periods =
        dt_us > 0 ? (static_cast<std::uint64_t>(dt_us) * 1000U + expected_ns / 2U) / expected_ns
                  : 0U;
    if (periods > 1U) {
      const std::uint64_t missing = periods - 1U;
      const std::uint32_t m = saturate<std::uint32_t>(missing);
      add_saturating(counters_.missing_packets, m);
      if (frame_open_) {
        add_saturating(frame_.missing_packets, m);
      }
    }
  }
  have_packet_ = true;
  previous_timestamp_us_ = layout.timestamp_us;
}

DatagramOutcome SensorPipeline::process_datagram(const std::uint8_t* data, std::size_t size,
                                                 std::int64_t host_time_us,
                                                 PointBufferBase* points) {
  DatagramOutcome outcome{};
  count_up(counters_.datagrams);
  completed_count_ = 0;
  decoded_now_ = false;
  points_ = points;
  points_at_call_start_ = points != nullptr ? static_cast<std::uint32_t>(points->size()) : 0U;
  first_point_of_next_frame_ = 0;

  if (data != nullptr && size == vlp16::kPositionPacketSize) {
    outcome.check = vlp16::check_position_packet(data, size);
    if (outcome.check == PacketCheck::ok) {
      count_up(counters_.position_packets);
    } else {
      count_check(counters_, outcome.check);
    }
    return outcome;
  }
  vlp16::PacketLayout layout{};
  outcome.check =
      vlp16::check_data_packet(data, size, config_.return_mode, config_.max_step_cdeg, layout);
  if (outcome.check != PacketCheck::ok) {
    count_check(counters_, outcome.check);
    return outcome;
  }
  const std::uint8_t product = data[vlp16::kProductOffset];
  if (!vlp16::is_known_product(product)) {
    count_up(counters_.unknown_product);
  }
  const SensorModel sensor = resolve_sensor(product, layout.timestamp_us, layout.groups);
  if (sensor == SensorModel::unknown) {
    count_up(counters_.awaiting_detection);
    return outcome;
  }
  if (laser_geometry(sensor) == nullptr) {
    count_up(counters_.unsupported_sensor);
    return outcome;
  }
  const Arrival arrival = place_on_timeline(layout);
  outcome.arrived = arrival != Arrival::duplicate;
  if (arrival != Arrival::accept) {
    return outcome;
  }
  count_up(counters_.data_packets);
  admit(data, layout, host_time_us);
  outcome.decoded = decoded_now_;
  outcome.frames_completed = completed_count_;
  const std::uint32_t appended =
      points != nullptr ? static_cast<std::uint32_t>(points->size()) - points_at_call_start_ : 0U;
  outcome.first_point_of_next_frame = completed_count_ > 0U ? first_point_of_next_frame_ : appended;
  return outcome;
}

void SensorPipeline::decode(const std::uint8_t* data, const vlp16::PacketLayout& layout,
                            std::int64_t host_time_us, std::uint32_t timeline) {
  if (timeline != decoded_timeline_) {
    // A new timeline: its stamps say nothing about lost packets since the old one, but the
    // azimuth goes on (a time resync of a running sensor), so the frame stays open and the
    // cut and coverage logic go on. The first group of this packet that lands in the open
    // frame marks it as spanning two timelines (never complete, no evidence); a frame that
    // the cut closes before that stays as it was, so a seam at the cut costs one frame.
    have_packet_ = false;
    decoded_timeline_ = timeline;
    seam_pending_ = frame_open_;
  }
  if (timeline == timeline_) {
    floor_us_ = layout.timestamp_us;
  }
  count_missing(layout);
  decoded_now_ = true;
  packet_time_us_ = resolve_packet_time(layout.timestamp_us, host_time_us);

  if (frame_open_ && layout.mode != frame_.return_mode) {
    finish_frame(false);  // a mode change never mixes two modes in one frame
  }
  if (frame_open_ && frame_.packets >= config_.max_packets_per_frame) {
    frame_.overlong = true;
    count_up(counters_.overlong_frames);
    finish_frame(false);
  }
  if (frame_open_) {
    frame_.packets += 1U;
    frame_.end_time_us = packet_time_us_;
  } else {
    frame_.return_mode = layout.mode;  // read by start_frame
    start_frame(false);
  }
  frame_.return_mode = layout.mode;
  if (seam_pending_ && frame_.packets == 1U) {
    seam_pending_ = false;  // the frame opened by this very packet holds one timeline only
  }

  if (points_ != nullptr) {
    PointVisitor visitor{*this, data, layout.mode == ReturnMode::dual};
    vlp16::walk_returns(data, layout, visitor);
  } else if (layout.mode == ReturnMode::dual) {
    accumulate_groups<true>(data, layout);
  } else {
    accumulate_groups<false>(data, layout);
  }
}

void SensorPipeline::on_group(std::uint16_t azimuth_cdeg) {
  // Both below one turn (checked packet, validated cut): one correction, no division.
  std::uint32_t rel = std::uint32_t{azimuth_cdeg} + kFullTurnCdeg - config_.cut_azimuth_cdeg;
  rel = rel >= kFullTurnCdeg ? rel - kFullTurnCdeg : rel;
  if (have_sequence_) {
    if (previous_rel_cdeg_ > rel && previous_rel_cdeg_ - rel > kHalfTurnCdeg) {
      const std::uint32_t tail = kFullTurnCdeg - previous_rel_cdeg_;
      if (tail <= config_.max_step_cdeg) {
        frame_.coverage_cdeg += tail;
      }
      finish_frame(true);
      start_frame(true);
      if (rel <= config_.max_step_cdeg) {
        frame_.coverage_cdeg += rel;
      }
    } else if (rel > previous_rel_cdeg_ && rel - previous_rel_cdeg_ <= config_.max_step_cdeg) {
      frame_.coverage_cdeg += rel - previous_rel_cdeg_;
    }
  }
  if (seam_pending_) {
    // The first group of a new timeline: in the frame that was open, or the first of a
    // frame the cut above has just begun (which then holds the new timeline only).
    seam_pending_ = false;
    if (frame_.packets > 1U) {
      frame_.spans_timelines = true;
    }
  }
  have_sequence_ = true;
  previous_rel_cdeg_ = rel;
}

void SensorPipeline::start_frame(bool begun_at_cut) {
  const ReturnMode mode = frame_.return_mode;
  frame_ = FrameInfo{};
  frame_.index = next_frame_index_;
  next_frame_index_ += 1U;
  frame_.begun_at_cut = begun_at_cut;
  frame_.start_time_us = packet_time_us_;
  frame_.end_time_us = packet_time_us_;
  frame_.packets = 1U;
  frame_.sensor = sensor_;
  frame_.return_mode = mode;
  accumulator_.reset();
  isolated_.reset();
  revolution_.reset();
  frame_open_ = true;
}

void SensorPipeline::finish_frame(bool ended_at_cut) {
  frame_open_ = false;
  // A datagram closes at most one forced and one cut frame.
  LIDARWX_ASSERT(completed_count_ < completed_.size());
  if (completed_count_ >= completed_.size()) {
    return;
  }
  FrameResult& out = completed_[completed_count_];
  completed_count_ = static_cast<std::uint8_t>(completed_count_ + 1U);
  out.info = frame_;
  out.info.ended_at_cut = ended_at_cut;
  if (out.info.coverage_cdeg > kFullTurnCdeg) {
    out.info.coverage_cdeg = kFullTurnCdeg;
  }
  out.info.complete = out.info.begun_at_cut && ended_at_cut && !out.info.overlong &&
                      !out.info.spans_timelines && out.info.missing_packets == 0U &&
                      out.info.coverage_cdeg == kFullTurnCdeg;
  out.moments = accumulator_.moments(config_.dual_counting);
  out.isolated = isolated_.counts();
  out.revolution = revolution_.summary();
  compute_features(out.moments, out.isolated, out.revolution, out.features);
  count_up(counters_.frames);
  if (!out.info.complete) {
    count_up(counters_.incomplete_frames);
  }
  if (points_ != nullptr) {
    first_point_of_next_frame_ =
        static_cast<std::uint32_t>(points_->size()) - points_at_call_start_;
  }
}

std::uint8_t SensorPipeline::release_held(std::int64_t received_before_us) {
  completed_count_ = 0;
  points_ = nullptr;
  while (held_count_ > 0U && completed_count_ == 0U &&
         held_[held_order_[0]].host_time_us < received_before_us) {
    release_oldest_held();
  }
  return completed_count_;
}

std::uint8_t SensorPipeline::flush() {
  completed_count_ = 0;
  points_ = nullptr;
  // Held packets first, in order, until one completes a frame (at most 2 per call).
  while (held_count_ > 0U && completed_count_ == 0U) {
    release_oldest_held();
  }
  if (held_count_ == 0U) {
    if (frame_open_ && completed_count_ < completed_.size()) {
      finish_frame(false);
    }
    if (!frame_open_) {
      have_sequence_ = false;
      have_packet_ = false;
      have_timeline_ = false;
      candidates_ = 0;
    }
  }
  return completed_count_;
}

static_assert(sizeof(SensorPipeline) <= kSensorPipelineBudgetBytes,
              "SensorPipeline outgrew its memory goal (docs/performance.md)");

}  // namespace lidarwx
