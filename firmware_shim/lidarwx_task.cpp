// C API over lidarwx::CyclicTask. The task lives in the caller's lidarwx_task_t, so this
// file owns no memory at all.
#include "lidarwx/lidarwx_task.h"

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "c_shim_internal.hpp"
#include "lidarwx/cyclic_task.hpp"

namespace {

using lidarwx::CyclicTask;
using lidarwx::CyclicTaskConfig;
using lidarwx::MonotonicUs;

constexpr std::uint32_t kMagic = 0x4C575854U;  // "LWXT"

/// What lives in a lidarwx_task_t: the task and the C frame observer it calls through.
struct TaskObject {
  CyclicTask task;
  lidarwx_frame_observer_fn observer = nullptr;
  void* observer_context = nullptr;
};

static_assert(sizeof(TaskObject) <= LIDARWX_TASK_STORAGE_SIZE,
              "raise LIDARWX_TASK_STORAGE_SIZE in lidarwx_task.h (C firmware must rebuild)");
static_assert(lidarwx::kCyclicTaskBudgetBytes <= LIDARWX_TASK_STORAGE_SIZE,
              "the C storage must hold any task within its memory goal");
static_assert(alignof(TaskObject) <= alignof(decltype(lidarwx_task_t::storage)),
              "lidarwx_task_t storage is under-aligned for CyclicTask");
// There is no destroy function: re-init or just dropping the storage must be harmless.
static_assert(std::is_trivially_destructible_v<TaskObject>,
              "CyclicTask needs a destructor call; add lidarwx_task_deinit");
static_assert(LIDARWX_CAN_QUEUED == static_cast<int>(lidarwx::CanSendResult::queued) &&
                  LIDARWX_CAN_BUSY == static_cast<int>(lidarwx::CanSendResult::busy) &&
                  LIDARWX_CAN_FAILED == static_cast<int>(lidarwx::CanSendResult::failed),
              "send results must mirror lidarwx::CanSendResult");
static_assert(
    LIDARWX_STATE_FAULT == static_cast<int>(lidarwx::SystemState::fault) &&
        LIDARWX_STATE_MODEL_MISMATCH == static_cast<int>(lidarwx::SystemState::model_mismatch) &&
        LIDARWX_STATE_SENSOR_TIMEOUT == static_cast<int>(lidarwx::SystemState::sensor_timeout) &&
        LIDARWX_STATE_DEGRADED_INPUT == static_cast<int>(lidarwx::SystemState::degraded_input) &&
        LIDARWX_STATE_VALID == static_cast<int>(lidarwx::SystemState::valid) &&
        LIDARWX_STATE_INIT == static_cast<int>(lidarwx::SystemState::init),
    "states must mirror lidarwx::SystemState");
static_assert(LIDARWX_WEATHER_CLEAR == static_cast<int>(lidarwx::WeatherClass::clear) &&
                  LIDARWX_WEATHER_RAIN == static_cast<int>(lidarwx::WeatherClass::rain) &&
                  LIDARWX_WEATHER_FOG == static_cast<int>(lidarwx::WeatherClass::fog) &&
                  LIDARWX_WEATHER_NOT_ASSESSABLE ==
                      static_cast<int>(lidarwx::WeatherClass::not_assessable),
              "weather classes must mirror lidarwx::WeatherClass");
static_assert(LIDARWX_FEATURE_COUNT == lidarwx::kFeatureCount &&
                  LIDARWX_CLASS_COUNT == lidarwx::kClassCount,
              "lidarwx_frame_result_t must hold every feature and class");
static_assert(sizeof(lidarwx_task_counters_t) == sizeof(lidarwx::TaskCounters),
              "a TaskCounters field was added or removed: update lidarwx_task_counters_t");

TaskObject* object_of(lidarwx_task_t* t) {
  return lidarwx::c_shim::object_in<TaskObject>(t->storage.bytes);
}
CyclicTask* task_of(lidarwx_task_t* t) { return &object_of(t)->task; }
const CyclicTask* task_of(const lidarwx_task_t* t) {
  return &lidarwx::c_shim::object_in<TaskObject>(t->storage.bytes)->task;
}

/// The task's FrameObserver: the frame as a lidarwx_frame_result_t to the C observer.
void observe_frame(void* context, const lidarwx::FrameResult& frame,
                   const lidarwx::QuantizedFeatures* quantized,
                   const lidarwx::WeatherDecision* decision) {
  const TaskObject& object = *static_cast<const TaskObject*>(context);
  if (object.observer == nullptr) {
    return;
  }
  lidarwx_frame_result_t c{};
  c.index = frame.info.index;
  c.start_time_us = frame.info.start_time_us;
  c.end_time_us = frame.info.end_time_us;
  c.packets = frame.info.packets;
  c.missing_packets = frame.info.missing_packets;
  c.coverage_cdeg = frame.info.coverage_cdeg;
  c.complete = frame.info.complete ? 1U : 0U;
  c.feature_valid_mask = frame.features.valid_mask;
  for (std::size_t f = 0; f < lidarwx::kFeatureCount; ++f) {
    c.feature[f] = frame.features.value[f];
  }
  if (quantized != nullptr && decision != nullptr) {
    c.classified = 1U;
    for (std::size_t f = 0; f < lidarwx::kFeatureCount; ++f) {
      c.feature_q[f] = quantized->x_q[f];
    }
    c.weather = static_cast<std::uint8_t>(decision->cls);
    c.assessable = decision->novelty.assessable ? 1U : 0U;
    c.novelty_reason = static_cast<std::uint8_t>(decision->novelty.reason);
    c.novelty_feature = decision->novelty.feature;
    c.novelty_distance_q16 = decision->novelty.distance_q16;
    c.confidence_q16 = decision->confidence_q16;
    for (std::size_t k = 0; k < lidarwx::kClassCount; ++k) {
      c.probability_q16[k] = decision->probability_q16[k];
      c.score_q32[k] = decision->score[k];
    }
    c.mor_m = decision->mor_m;
    c.mor_low_m = decision->mor_low_m;
    c.mor_high_m = decision->mor_high_m;
    c.rain_rate_q8 = decision->rain_rate_q8;
    c.rain_low_q8 = decision->rain_low_q8;
    c.rain_high_q8 = decision->rain_high_q8;
    c.saturated_features = decision->saturated_features;
  }
  object.observer(object.observer_context, &c);
}

bool ready(const lidarwx_task_t* t) { return t != nullptr && t->magic == kMagic; }

CyclicTaskConfig to_cpp(const lidarwx_task_config_t& c, const lidarwx_model_t* model) {
  CyclicTaskConfig t;
  t.can.status_id = c.status_can_id;
  t.can.diagnostics_id = c.diagnostics_can_id;
  t.can.quantities_id = c.quantities_can_id;
  t.can.extended_ids = c.extended_can_ids != 0U;
  t.can.status_data_id = c.status_data_id;
  t.can.diagnostics_data_id = c.diagnostics_data_id;
  t.can.quantities_data_id = c.quantities_data_id;
  t.can.status_cycle_us = c.status_cycle_us;
  t.can.diagnostics_cycle_us = c.diagnostics_cycle_us;
  t.tracker.sensor_timeout_us = c.sensor_timeout_us;
  t.send_status_at_frame_end = c.send_status_at_frame_end != 0U;
  t.pipeline.reorder_depth = c.reorder_depth;
  t.max_datagrams_per_step = c.max_datagrams_per_step;
  t.host_time_offset_us = c.host_time_offset_us;
  if (model != nullptr) {  // the features must be computed as the model was trained
    t.pipeline.roi = model->image->identity.roi;
    t.pipeline.dual_counting = model->image->identity.dual_counting;
  }
  return t;
}

/// A C poll callback as the task's PacketSource; a null callback has nothing pending.
class CallbackSource final : public lidarwx::PacketSource {
 public:
  CallbackSource(lidarwx_datagram_poll_fn poll_fn, void* context)
      : poll_(poll_fn), context_(context) {}
  bool poll(std::uint8_t* buffer, std::size_t capacity, std::size_t& size,
            MonotonicUs& receive_time_us) override {
    return poll_ != nullptr && poll_(context_, buffer, capacity, &size, &receive_time_us) == 1;
  }

 private:
  lidarwx_datagram_poll_fn poll_;
  void* context_;
};

/// A C send callback as the task's CanSink.
class CallbackSink final : public lidarwx::CanSink {
 public:
  CallbackSink(lidarwx_can_send_fn send_fn, void* context) : send_(send_fn), context_(context) {}
  lidarwx::CanSendResult send(const lidarwx::CanFrame& frame) override {
    lidarwx_can_frame_t c{};
    c.id = frame.id;
    c.extended = frame.extended ? 1U : 0U;
    c.dlc = frame.dlc;
    for (std::size_t i = 0; i < frame.data.size(); ++i) {
      c.data[i] = frame.data[i];
    }
    switch (send_(context_, &c)) {
      case LIDARWX_CAN_QUEUED: return lidarwx::CanSendResult::queued;
      case LIDARWX_CAN_BUSY: return lidarwx::CanSendResult::busy;
      default: return lidarwx::CanSendResult::failed;
    }
  }

 private:
  lidarwx_can_send_fn send_;
  void* context_;
};

}  // namespace

extern "C" {

void lidarwx_task_config_default(lidarwx_task_config_t* config) {
  if (config == nullptr) {
    return;
  }
  const CyclicTaskConfig d{};
  *config = lidarwx_task_config_t{};
  config->status_can_id = d.can.status_id;
  config->diagnostics_can_id = d.can.diagnostics_id;
  config->quantities_can_id = d.can.quantities_id;
  config->extended_can_ids = d.can.extended_ids ? 1U : 0U;
  config->status_data_id = d.can.status_data_id;
  config->diagnostics_data_id = d.can.diagnostics_data_id;
  config->quantities_data_id = d.can.quantities_data_id;
  config->status_cycle_us = d.can.status_cycle_us;
  config->diagnostics_cycle_us = d.can.diagnostics_cycle_us;
  config->sensor_timeout_us = d.tracker.sensor_timeout_us;
  config->send_status_at_frame_end = d.send_status_at_frame_end ? 1U : 0U;
  config->reorder_depth = d.pipeline.reorder_depth;
  config->max_datagrams_per_step = d.max_datagrams_per_step;
  config->host_time_offset_us = d.host_time_offset_us;
}

size_t lidarwx_task_required_size(void) { return sizeof(TaskObject); }

int lidarwx_task_init(lidarwx_task_t* task, const lidarwx_task_config_t* config,
                      const lidarwx_model_t* model) {
  if (task == nullptr) {
    return LIDARWX_INVALID_ARGUMENT;
  }
  lidarwx_task_config_t c{};
  if (config != nullptr) {
    c = *config;
  } else {
    lidarwx_task_config_default(&c);
  }
  task->magic = 0U;
  CyclicTask* t = &lidarwx::c_shim::construct_in<TaskObject>(task->storage.bytes)->task;
  const lidarwx::Status status =
      t->configure(to_cpp(c, model), model != nullptr ? model->image : nullptr);
  if (status == lidarwx::Status::ok) {
    task->magic = kMagic;
  }
  return static_cast<int>(status);
}

int lidarwx_task_feed(lidarwx_task_t* task, const uint8_t* data, size_t size, int64_t received_us) {
  if (!ready(task)) {
    return LIDARWX_INVALID_ARGUMENT;
  }
  // A null data pointer is counted as wrong_size by the pipeline, like any bad datagram.
  task_of(task)->ingest(data, size, received_us);
  return LIDARWX_OK;
}

int lidarwx_task_step(lidarwx_task_t* task, int64_t now_us, lidarwx_datagram_poll_fn poll,
                      void* poll_context, lidarwx_can_send_fn send, void* send_context,
                      lidarwx_step_report_t* report) {
  if (!ready(task) || send == nullptr) {
    return LIDARWX_INVALID_ARGUMENT;
  }
  CallbackSource source(poll, poll_context);
  CallbackSink sink(send, send_context);
  const lidarwx::StepReport r = task_of(task)->step(now_us, source, sink);
  if (report != nullptr) {
    report->datagrams = r.datagrams;
    report->frames_completed = r.frames_completed;
    report->frames_classified = r.frames_classified;
    report->frames_sent = r.frames_sent;
    report->send_busy = r.send_busy;
    report->send_failed = r.send_failed;
    report->datagram_budget_exhausted = r.datagram_budget_exhausted ? 1U : 0U;
  }
  return LIDARWX_OK;
}

int lidarwx_task_set_frame_observer(lidarwx_task_t* task, lidarwx_frame_observer_fn observer,
                                    void* context) {
  if (!ready(task)) {
    return LIDARWX_INVALID_ARGUMENT;
  }
  TaskObject* object = object_of(task);
  object->observer = observer;
  object->observer_context = context;
  object->task.set_frame_observer(observer != nullptr ? observe_frame : nullptr, object);
  return LIDARWX_OK;
}

int lidarwx_task_note_deadline_miss(lidarwx_task_t* task, uint32_t n) {
  if (!ready(task)) {
    return LIDARWX_INVALID_ARGUMENT;
  }
  task_of(task)->note_deadline_miss(n);
  return LIDARWX_OK;
}

int lidarwx_task_set_fault(lidarwx_task_t* task, int fault) {
  if (!ready(task)) {
    return LIDARWX_INVALID_ARGUMENT;
  }
  task_of(task)->set_fault(fault != 0);
  return LIDARWX_OK;
}

int lidarwx_task_status(const lidarwx_task_t* task, lidarwx_weather_status_t* out) {
  if (!ready(task) || out == nullptr) {
    return LIDARWX_INVALID_ARGUMENT;
  }
  const lidarwx::WeatherStatus& s = task_of(task)->status();
  *out = lidarwx_weather_status_t{};
  out->state = static_cast<std::uint8_t>(s.state);
  out->valid = s.valid ? 1U : 0U;
  out->weather = static_cast<std::uint8_t>(s.not_assessable ? lidarwx::WeatherClass::not_assessable
                                                            : s.weather);
  out->confidence_q16 = s.confidence_q16;
  out->mor_available = s.mor_available ? 1U : 0U;
  out->mor_m = s.mor_m;
  out->mor_interval_available = s.mor_interval_available ? 1U : 0U;
  out->mor_low_m = s.mor_low_m;
  out->mor_high_m = s.mor_high_m;
  out->rain_rate_available = s.rain_rate_available ? 1U : 0U;
  out->rain_rate_q8 = s.rain_rate_q8;
  out->rain_interval_available = s.rain_interval_available ? 1U : 0U;
  out->rain_low_q8 = s.rain_low_q8;
  out->rain_high_q8 = s.rain_high_q8;
  out->loss_permille = s.loss_permille;
  return LIDARWX_OK;
}

int lidarwx_task_read_counters(const lidarwx_task_t* task, lidarwx_counters_t* decode,
                               lidarwx_task_counters_t* counters) {
  if (!ready(task)) {
    return LIDARWX_INVALID_ARGUMENT;
  }
  const CyclicTask& t = *task_of(task);
  if (decode != nullptr) {
    lidarwx::c_shim::copy_counters(t.decode_counters(), decode);
  }
  if (counters != nullptr) {
    const lidarwx::TaskCounters& c = t.counters();
    counters->steps = c.steps;
    counters->datagrams = c.datagrams;
    counters->frames = c.frames;
    counters->frames_classified = c.frames_classified;
    counters->status_frames_sent = c.status_frames_sent;
    counters->diagnostics_frames_sent = c.diagnostics_frames_sent;
    counters->quantities_frames_sent = c.quantities_frames_sent;
    counters->send_busy = c.send_busy;
    counters->send_failed = c.send_failed;
    counters->frames_superseded = c.frames_superseded;
    counters->missed_slots = c.missed_slots;
    counters->datagram_budget_exhausted = c.datagram_budget_exhausted;
    counters->deadline_misses = c.deadline_misses;
    counters->model_mismatch_frames = c.model_mismatch_frames;
  }
  return LIDARWX_OK;
}

}  // extern "C"
