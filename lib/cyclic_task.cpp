#include "lidarwx/cyclic_task.hpp"

#include "lidarwx/assert.hpp"
#include "lidarwx/fixed_point.hpp"

namespace lidarwx {
namespace {

// What can be decided before any packet: the tables and the configured pipeline.
ModelCheck check_model_against_config(const ModelIdentity& identity, bool tables_ok,
                                      const PipelineConfig& pipeline) {
  if (!tables_ok) {
    return ModelCheck::out_of_range;
  }
  if (identity.feature_version != kFeatureDefinitionVersion) {
    return ModelCheck::feature_version_mismatch;
  }
  if (pipeline.sensor != SensorModel::unknown && pipeline.sensor != identity.sensor) {
    return ModelCheck::sensor_mismatch;
  }
  vlp16::ReturnMode mode = vlp16::ReturnMode::strongest;
  if (vlp16::forced_return_mode(pipeline.return_mode, mode) && mode != identity.return_mode) {
    return ModelCheck::return_mode_mismatch;
  }
  if (!same_roi(pipeline.roi, identity.roi)) {
    return ModelCheck::roi_mismatch;
  }
  if (pipeline.dual_counting != identity.dual_counting) {
    return ModelCheck::counting_mismatch;
  }
  return ModelCheck::ok;
}

// Next slot strictly after `now` on the grid due + k * cycle; counts skipped slots.
MonotonicUs next_slot(MonotonicUs due, MonotonicUs cycle, MonotonicUs now, std::uint32_t& missed) {
  MonotonicUs next = due + cycle;
  if (next <= now) {
    const MonotonicUs skipped = (now - next) / cycle + 1;
    add_saturating(missed, saturate<std::uint32_t>(skipped));
    next += skipped * cycle;
  }
  return next;
}

}  // namespace

Status validate(const CyclicTaskConfig& config) {
  if (validate(config.pipeline) != Status::ok || validate(config.tracker) != Status::ok ||
      validate(config.can) != Status::ok || config.max_datagrams_per_step == 0U ||
      config.max_datagrams_per_step > kMaxDatagramsPerStepLimit || config.reorder_hold_us < 0 ||
      config.reorder_hold_us > 1000000) {
    return Status::invalid_argument;
  }
  return Status::ok;
}

Status CyclicTask::configure(const CyclicTaskConfig& config) {
  return configure_with(config, nullptr, nullptr);
}

Status CyclicTask::configure(const CyclicTaskConfig& config, const ModelImage* model) {
  return configure_with(config, model, nullptr);
}

Status CyclicTask::configure(const CyclicTaskConfig& config, const CompiledModel* model) {
  return configure_with(config, nullptr, model);
}

const ModelIdentity& CyclicTask::model_identity() const {
  return compiled_ != nullptr ? compiled_->identity : model_->identity;
}

std::uint8_t CyclicTask::model_regression_heads() const {
  return compiled_ != nullptr ? compiled_->tables.regression_heads
                              : model_->tables.regression_heads;
}

Status CyclicTask::configure_with(const CyclicTaskConfig& config, const ModelImage* image,
                                  const CompiledModel* compiled) {
  if (validate(config) != Status::ok) {
    return Status::invalid_argument;
  }
  config_ = config;
  model_ = image;
  compiled_ = compiled;
  configured_model_check_ =
      has_model() ? check_model_against_config(
                        model_identity(),
                        compiled != nullptr ? tables_in_range(compiled->tables, compiled->novelty)
                                            : tables_in_range(image->tables),
                        config.pipeline)
                  : ModelCheck::ok;
  model_check_ = configured_model_check_;
  if (pipeline_.configure(config.pipeline) != Status::ok ||
      tracker_.configure(config.tracker) != Status::ok) {
    LIDARWX_ASSERT(false);  // unreachable: both validated above
    configured_ = false;
    return Status::invalid_argument;
  }
  tracker_.set_fault(false);
  const bool usable = has_model() && configured_model_check_ == ModelCheck::ok;
  tracker_.set_model(usable, usable ? model_regression_heads() : std::uint8_t{0});
  encoder_.reset();
  schedule_started_ = false;
  last_status_encoded_ = 0;
  last_status_state_ = SystemState::init;
  status_pending_ = false;
  quantities_pending_ = false;
  diagnostics_pending_ = false;
  last_roi_points_ = 0;
  last_saturated_features_ = 0;
  last_novelty_ = NoveltyResult{};
  counters_ = TaskCounters{};
  configured_ = true;
  return Status::ok;
}

void CyclicTask::note_deadline_miss(std::uint32_t n) {
  add_saturating(counters_.deadline_misses, n);
}

bool CyclicTask::model_usable_for(const FrameInfo& info) {
  if (!has_model() || configured_model_check_ != ModelCheck::ok) {
    return false;
  }
  ModelCheck check = ModelCheck::ok;
  const ModelIdentity& identity = model_identity();
  if (info.sensor != identity.sensor) {
    check = ModelCheck::sensor_mismatch;
  } else if (info.return_mode != identity.return_mode) {
    check = ModelCheck::return_mode_mismatch;
  }
  model_check_ = check;
  const bool usable = check == ModelCheck::ok;
  tracker_.set_model(usable, usable ? model_regression_heads() : std::uint8_t{0});
  if (!usable) {
    count_up(counters_.model_mismatch_frames);
  }
  return usable;
}

void CyclicTask::handle_frame(const FrameResult& frame, StepReport& report) {
  count_up(counters_.frames);
  count_up(report.frames_completed);
  const std::uint64_t samples = frame.moments.samples();
  last_roi_points_ = saturate<std::uint32_t>(samples);
  WeatherDecision decision{};
  QuantizedFeatures quantized{};
  bool classified = false;
  if (model_usable_for(frame.info)) {
    if (compiled_ != nullptr) {
      quantize_features(frame.features, compiled_->tables, quantized, nullptr);
      decision = classify(quantized, compiled_->tables, compiled_->novelty);
    } else {
      quantize_features(frame.features, model_->tables, quantized, nullptr);
      decision = classify(quantized, model_->tables);
    }
    classified = true;
    last_saturated_features_ = decision.saturated_features;
    last_novelty_ = decision.novelty;
    count_up(counters_.frames_classified);
    count_up(report.frames_classified);
  }
  tracker_.note_frame(frame.info, classified ? &decision : nullptr);
  if (observer_ != nullptr) {
    observer_(observer_context_, frame, classified ? &quantized : nullptr,
              classified ? &decision : nullptr);
  }
}

void CyclicTask::schedule(MonotonicUs now, bool frame_ended) {
  const MonotonicUs cycle = config_.can.status_cycle_us;
  if (!schedule_started_) {
    schedule_started_ = true;
    next_status_due_ = now;  // the first status goes out at once (state INIT)
    next_diagnostics_due_ = now;
  }
  // Frame-synchronous mode: news (a finished frame, a new system state) goes out at once,
  // at most every half cycle; the timer keeps the cycle when nothing happens.
  const bool news = frame_ended || tracker_.status().state != last_status_state_;
  const bool event =
      config_.send_status_at_frame_end && news && now - last_status_encoded_ >= cycle / 2;
  if (event || now >= next_status_due_) {
    if (status_pending_) {
      count_up(counters_.frames_superseded);
    }
    if (quantities_pending_) {
      count_up(counters_.frames_superseded);
    }
    status_pending_ =
        encoder_.encode_status(config_.can, tracker_.status(), pending_status_) == Status::ok;
    // The intervals travel with the status they belong to, same moment, same cycle.
    quantities_pending_ = encoder_.encode_quantities(config_.can, tracker_.status(),
                                                     pending_quantities_) == Status::ok;
    last_status_encoded_ = now;
    last_status_state_ = tracker_.status().state;
    if (!config_.send_status_at_frame_end) {
      next_status_due_ = next_slot(next_status_due_, cycle, now, counters_.missed_slots);
    } else {
      // After a frame end the timer waits 1.5 cycles, so the next frame end (one revolution
      // later) comes first; after a timer send it keeps the plain cycle.
      next_status_due_ = now + (frame_ended ? cycle + cycle / 2 : cycle);
    }
  }
  if (now >= next_diagnostics_due_) {
    if (diagnostics_pending_) {
      count_up(counters_.frames_superseded);
    }
    diagnostics_pending_ =
        encoder_.encode_diagnostics(config_.can, diagnostics(), pending_diagnostics_) == Status::ok;
    next_diagnostics_due_ = next_slot(next_diagnostics_due_, config_.can.diagnostics_cycle_us, now,
                                      counters_.missed_slots);
  }
}

void CyclicTask::send_pending(CanSink& sink, StepReport& report) {
  bool queue_full = false;
  auto send = [&](const CanFrame& frame, bool& pending, std::uint32_t& sent_counter) {
    if (!pending || queue_full) {
      return;
    }
    switch (sink.send(frame)) {
      case CanSendResult::queued:
        pending = false;
        count_up(sent_counter);
        count_up(report.frames_sent);
        break;
      case CanSendResult::busy:
        queue_full = true;
        count_up(counters_.send_busy);
        count_up(report.send_busy);
        break;
      case CanSendResult::failed:
        pending = false;
        count_up(counters_.send_failed);
        count_up(report.send_failed);
        break;
    }
  };
  send(pending_status_, status_pending_, counters_.status_frames_sent);
  send(pending_quantities_, quantities_pending_, counters_.quantities_frames_sent);
  send(pending_diagnostics_, diagnostics_pending_, counters_.diagnostics_frames_sent);
}

void CyclicTask::process(const std::uint8_t* data, std::size_t size, MonotonicUs received_us,
                         StepReport& report) {
  count_up(report.datagrams);
  count_up(counters_.datagrams);
  const DatagramOutcome outcome =
      pipeline_.process_datagram(data, size, received_us + config_.host_time_offset_us);
  if (outcome.arrived) {  // also while held for reordering or confirming a fresh timeline
    tracker_.note_packet(received_us);
  }
  for (std::uint8_t k = 0; k < outcome.frames_completed; ++k) {
    handle_frame(pipeline_.completed_frame(k), report);
  }
}

void CyclicTask::ingest(const std::uint8_t* data, std::size_t size, MonotonicUs received_us) {
  if (configured_) {
    process(data, size, received_us, ingested_);
  }
}

StepReport CyclicTask::step(MonotonicUs now, PacketSource& source, CanSink& sink) {
  StepReport report = ingested_;
  ingested_ = StepReport{};
  if (!configured_) {
    return report;
  }
  count_up(counters_.steps);
  std::uint16_t polled = 0;
  for (; polled < config_.max_datagrams_per_step; ++polled) {
    std::size_t size = 0;
    MonotonicUs received_us = now;
    if (!source.poll(datagram_.data(), datagram_.size(), size, received_us)) {
      break;
    }
    if (size > datagram_.size()) {
      size = 0;  // a source breaking its contract: counted by the pipeline as wrong size
    }
    process(datagram_.data(), size, received_us, report);
  }
  // Bounded: each call decodes at least one held packet or returns 0.
  const std::int64_t received_before = now + config_.host_time_offset_us - config_.reorder_hold_us;
  for (std::uint8_t k = 0; k <= kMaxReorderDepth; ++k) {
    const std::uint8_t n = pipeline_.release_held(received_before);
    if (n == 0U) {
      break;
    }
    for (std::uint8_t i = 0; i < n; ++i) {
      handle_frame(pipeline_.completed_frame(i), report);
    }
  }
  if (polled == config_.max_datagrams_per_step) {
    report.datagram_budget_exhausted = true;
    count_up(counters_.datagram_budget_exhausted);
  }
  tracker_.update(now);
  schedule(now, report.frames_completed > 0);
  send_pending(sink, report);
  return report;
}

DiagnosticCounters CyclicTask::diagnostics() const {
  const DecodeCounters& d = pipeline_.counters();
  DiagnosticCounters c;
  c.datagrams = d.datagrams;
  c.missing_packets = d.missing_packets;
  c.malformed_datagrams = malformed_datagrams(d);
  c.frames = d.frames;
  c.incomplete_frames = d.incomplete_frames;
  c.loss_permille = tracker_.status().loss_permille;
  c.frames_classified = counters_.frames_classified;
  c.roi_points = last_roi_points_;
  c.saturated_features = last_saturated_features_;
  c.deadline_misses = counters_.deadline_misses;
  c.can_send_busy = counters_.send_busy;
  c.can_send_failed = counters_.send_failed;
  c.datagram_budget_exhausted = counters_.datagram_budget_exhausted;
  c.frames_superseded = counters_.frames_superseded;
  c.model_check = !has_model() ? kModelCheckNoModel : static_cast<std::uint8_t>(model_check_);
  c.timeline_resyncs = d.timeline_resyncs;
  c.reordered_packets = d.reordered_packets;
  c.output_faults = output_faults_;
  c.not_assessable_frames = tracker_.status().not_assessable_frames;
  c.last_novelty_distance_q16 = last_novelty_.distance_q16;
  c.last_novelty_reason = static_cast<std::uint8_t>(last_novelty_.reason);
  c.last_novelty_feature = last_novelty_.feature;
  return c;
}

static_assert(sizeof(CyclicTask) <= kCyclicTaskBudgetBytes,
              "CyclicTask outgrew its memory goal (docs/performance.md)");

}  // namespace lidarwx
