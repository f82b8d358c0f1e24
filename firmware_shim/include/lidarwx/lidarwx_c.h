/* C API of the lidarwx device library, for C firmware. C99 and C++.
 *
 * Memory: the caller owns a lidarwx_sensor_t (static or on a task stack,
 * LIDARWX_SENSOR_STORAGE_SIZE bytes plus a few; lidarwx_bench_pipeline prints how much of
 * it the pipeline uses); the library never allocates. Nothing here blocks, reads a clock or throws.
 * Not thread-safe: one sensor object per task, or the caller serialises access. */
#ifndef LIDARWX_LIDARWX_C_H
#define LIDARWX_LIDARWX_C_H

#include <stddef.h>
#include <stdint.h>

#include "lidarwx/decode_counter_list.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Status codes; the values mirror lidarwx::Status. */
#define LIDARWX_OK 0
#define LIDARWX_INVALID_ARGUMENT 1 /* also: null pointer, uninitialised sensor, bad index */
#define LIDARWX_BUFFER_FULL 2
#define LIDARWX_UNSUPPORTED 3

#define LIDARWX_FEATURE_COUNT 49
/* Pass as host_time_us when no host time is known (the packet's hour is used as is). */
#define LIDARWX_NO_HOST_TIME INT64_MIN

/* Bytes reserved for the C++ pipeline. Fixed so that C code can allocate the object
 * statically; lidarwx_c.cpp fails to compile if the pipeline outgrows it. */
#define LIDARWX_SENSOR_STORAGE_SIZE 8192

/* Opaque: touch only through the functions below. The union gives 8-byte alignment
 * without C11 _Alignas. */
typedef struct lidarwx_sensor {
  union {
    unsigned char bytes[LIDARWX_SENSOR_STORAGE_SIZE];
    uint64_t align_u64;
    double align_double;
    void* align_pointer;
  } storage;
  uint32_t magic;    /* set by lidarwx_sensor_init, guards against use before init */
  uint8_t completed; /* frames completed by the last feed or flush */
} lidarwx_sensor_t;

typedef struct lidarwx_frame {
  uint32_t index;         /* 0, 1, 2 ... in emission order */
  uint8_t complete;       /* 1: both cuts seen, full coverage, no packet missing */
  uint32_t coverage_cdeg; /* azimuth swept without gaps, 0..36000 */
  uint32_t packets;
  uint32_t missing_packets;
  int64_t start_time_us;
  int64_t end_time_us;
  uint64_t valid_mask;                    /* bit f set when features[f] is defined */
  double features[LIDARWX_FEATURE_COUNT]; /* order and units: docs/features.md */
} lidarwx_frame_t;

/* Data-fault counters: one uint32 per entry of decode_counter_list.h, in its order and
 * with its names (monotonic, saturating). */
#define LIDARWX_C_COUNTER_FIELD(name) uint32_t name;
#define LIDARWX_C_CHECK_FIELD(name, text) uint32_t name;
typedef struct lidarwx_counters {
  LIDARWX_DECODE_COUNTERS(LIDARWX_C_COUNTER_FIELD, LIDARWX_C_CHECK_FIELD)
} lidarwx_counters_t;
#undef LIDARWX_C_CHECK_FIELD
#undef LIDARWX_C_COUNTER_FIELD

/* Constructs the pipeline with the default configuration. May be called again to reset. */
int lidarwx_sensor_init(lidarwx_sensor_t* sensor);

/* Largest reorder window (lidarwx::kMaxReorderDepth), in packets. */
#define LIDARWX_MAX_REORDER_DEPTH 2

/* Reconfigures the pipeline with a reorder window of `depth` packets (0 = off, the
 * default; docs/frame-assembly.md): a packet up to `depth` slots late is decoded in order,
 * at `depth` packet periods of latency. Resets all state and counters, like init.
 * LIDARWX_INVALID_ARGUMENT for depth > LIDARWX_MAX_REORDER_DEPTH or an uninitialised
 * sensor (left as it was). */
int lidarwx_sensor_set_reorder_depth(lidarwx_sensor_t* sensor, unsigned depth);

/* Feeds one UDP payload. Returns the number of frames it completed (0..2); read them
 * with lidarwx_sensor_frame before the next feed. Returns 0 if sensor is not initialised. */
unsigned lidarwx_sensor_feed(lidarwx_sensor_t* sensor, const uint8_t* data, size_t size,
                             int64_t host_time_us);

/* End of stream: decodes packets held in the reorder window (none with the default
 * configuration), then closes the current partial frame. Returns the frames completed
 * (0..2); call it until it returns 0. */
unsigned lidarwx_sensor_flush(lidarwx_sensor_t* sensor);

/* Copies completed frame i (i < value returned by the last feed or flush). */
int lidarwx_sensor_frame(const lidarwx_sensor_t* sensor, unsigned i, lidarwx_frame_t* out);

int lidarwx_sensor_counters(const lidarwx_sensor_t* sensor, lidarwx_counters_t* out);

#ifdef __cplusplus
}
#endif

#endif /* LIDARWX_LIDARWX_C_H */
