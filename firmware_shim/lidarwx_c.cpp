// C API over lidarwx::SensorPipeline. The pipeline lives in the caller's
// lidarwx_sensor_t, so this file owns no memory at all.
#include "lidarwx/lidarwx_c.h"

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "c_shim_internal.hpp"
#include "lidarwx/sensor_pipeline.hpp"

namespace {

using lidarwx::SensorPipeline;

constexpr std::uint32_t kMagic = 0x4C575831U;  // "LWX1"

static_assert(sizeof(SensorPipeline) <= LIDARWX_SENSOR_STORAGE_SIZE,
              "raise LIDARWX_SENSOR_STORAGE_SIZE in lidarwx_c.h (C firmware must rebuild)");
static_assert(alignof(SensorPipeline) <= alignof(decltype(lidarwx_sensor_t::storage)),
              "lidarwx_sensor_t storage is under-aligned for SensorPipeline");
// There is no destroy function: re-init or just dropping the storage must be harmless.
static_assert(std::is_trivially_destructible_v<SensorPipeline>,
              "SensorPipeline needs a destructor call; add lidarwx_sensor_deinit");
static_assert(LIDARWX_FEATURE_COUNT == lidarwx::kFeatureCount, "feature count mismatch");
static_assert(LIDARWX_OK == static_cast<int>(lidarwx::Status::ok) &&
                  LIDARWX_INVALID_ARGUMENT == static_cast<int>(lidarwx::Status::invalid_argument) &&
                  LIDARWX_BUFFER_FULL == static_cast<int>(lidarwx::Status::buffer_full) &&
                  LIDARWX_UNSUPPORTED == static_cast<int>(lidarwx::Status::unsupported),
              "status codes must mirror lidarwx::Status");
static_assert(LIDARWX_NO_HOST_TIME == lidarwx::kNoHostTime, "no-host-time sentinel mismatch");
static_assert(LIDARWX_MAX_REORDER_DEPTH == lidarwx::kMaxReorderDepth, "reorder depth mismatch");

SensorPipeline* pipeline(lidarwx_sensor_t* s) {
  return lidarwx::c_shim::object_in<SensorPipeline>(s->storage.bytes);
}
const SensorPipeline* pipeline(const lidarwx_sensor_t* s) {
  return lidarwx::c_shim::object_in<SensorPipeline>(s->storage.bytes);
}

bool ready(const lidarwx_sensor_t* s) { return s != nullptr && s->magic == kMagic; }

}  // namespace

extern "C" {

int lidarwx_sensor_init(lidarwx_sensor_t* sensor) {
  if (sensor == nullptr) {
    return LIDARWX_INVALID_ARGUMENT;
  }
  sensor->magic = 0U;
  sensor->completed = 0U;
  SensorPipeline* p = lidarwx::c_shim::construct_in<SensorPipeline>(sensor->storage.bytes);
  const lidarwx::Status status = p->configure(lidarwx::PipelineConfig{});
  if (status == lidarwx::Status::ok) {
    sensor->magic = kMagic;
  }
  return static_cast<int>(status);
}

int lidarwx_sensor_set_reorder_depth(lidarwx_sensor_t* sensor, unsigned depth) {
  if (!ready(sensor) || depth > LIDARWX_MAX_REORDER_DEPTH) {
    return LIDARWX_INVALID_ARGUMENT;
  }
  lidarwx::PipelineConfig config = pipeline(sensor)->config();
  config.reorder_depth = static_cast<std::uint8_t>(depth);
  sensor->completed = 0U;
  return static_cast<int>(pipeline(sensor)->configure(config));
}

unsigned lidarwx_sensor_feed(lidarwx_sensor_t* sensor, const uint8_t* data, size_t size,
                             int64_t host_time_us) {
  if (!ready(sensor)) {
    return 0U;
  }
  // A null data pointer is counted as wrong_size by the pipeline, like any bad datagram.
  const lidarwx::DatagramOutcome outcome =
      pipeline(sensor)->process_datagram(data, size, host_time_us);
  sensor->completed = outcome.frames_completed;
  return outcome.frames_completed;
}

unsigned lidarwx_sensor_flush(lidarwx_sensor_t* sensor) {
  if (!ready(sensor)) {
    return 0U;
  }
  sensor->completed = pipeline(sensor)->flush();
  return sensor->completed;
}

int lidarwx_sensor_frame(const lidarwx_sensor_t* sensor, unsigned i, lidarwx_frame_t* out) {
  if (!ready(sensor) || out == nullptr || i >= sensor->completed) {
    return LIDARWX_INVALID_ARGUMENT;
  }
  const lidarwx::FrameResult& frame =
      pipeline(sensor)->completed_frame(static_cast<std::uint8_t>(i));
  out->index = frame.info.index;
  out->complete = frame.info.complete ? 1U : 0U;
  out->coverage_cdeg = frame.info.coverage_cdeg;
  out->packets = frame.info.packets;
  out->missing_packets = frame.info.missing_packets;
  out->start_time_us = frame.info.start_time_us;
  out->end_time_us = frame.info.end_time_us;
  out->valid_mask = frame.features.valid_mask;
  for (std::size_t f = 0; f < lidarwx::kFeatureCount; ++f) {
    out->features[f] = frame.features.value[f];
  }
  return LIDARWX_OK;
}

int lidarwx_sensor_counters(const lidarwx_sensor_t* sensor, lidarwx_counters_t* out) {
  if (!ready(sensor) || out == nullptr) {
    return LIDARWX_INVALID_ARGUMENT;
  }
  lidarwx::c_shim::copy_counters(pipeline(sensor)->counters(), out);
  return LIDARWX_OK;
}

}  // extern "C"
