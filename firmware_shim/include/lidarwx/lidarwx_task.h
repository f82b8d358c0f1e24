/* C API of the whole device task (lidarwx::CyclicTask): lidar datagrams in, the weather
 * status, quantities and diagnostics CAN frames out, E2E-protected. C99 and C++.
 *
 * Memory: the caller owns a lidarwx_task_t (static, LIDARWX_TASK_STORAGE_SIZE bytes plus a
 * word); the library never allocates. lidarwx_task_required_size() says how much of the
 * storage the task really uses. A model lives in flash; the task keeps a pointer to it.
 * Nothing here blocks, reads a clock or throws; the caller passes its monotonic time.
 * Not thread-safe: one task per thread of control, or the caller serialises access (for
 * example, an Ethernet receive interrupt queues datagrams, the task thread feeds them).
 *
 * Typical cycle (every 10 ms):
 *   while (driver_has_datagram(&d)) lidarwx_task_feed(&task, d.bytes, d.size, d.time_us);
 *   lidarwx_task_step(&task, now_us, NULL, NULL, can_send, &can, NULL);
 * or let the task poll the driver: lidarwx_task_step(&task, now_us, poll, &eth, ...). */
#ifndef LIDARWX_LIDARWX_TASK_H
#define LIDARWX_LIDARWX_TASK_H

#include <stddef.h>
#include <stdint.h>

#include "lidarwx/lidarwx_c.h" /* status codes, lidarwx_counters_t */

#ifdef __cplusplus
extern "C" {
#endif

/* Bytes reserved for the C++ task. Fixed so that C code can allocate the object
 * statically; lidarwx_task.cpp fails to compile if the task outgrows it. */
#define LIDARWX_TASK_STORAGE_SIZE 12288

/* Opaque: touch only through the functions below (8-byte aligned without C11). */
typedef struct lidarwx_task {
  union {
    unsigned char bytes[LIDARWX_TASK_STORAGE_SIZE];
    uint64_t align_u64;
    double align_double;
    void* align_pointer;
  } storage;
  uint32_t magic; /* set by lidarwx_task_init, guards against use before init */
} lidarwx_task_t;

/* A weather model with the identity it was trained for (lidarwx::CompiledModel), in flash.
 * Each shipped model has its own function, so the linker keeps only the models used. */
typedef struct lidarwx_model lidarwx_model_t;
const lidarwx_model_t* lidarwx_model_vlp16_strongest(void); /* strongest or last return */
const lidarwx_model_t* lidarwx_model_vlp16_dual(void);      /* dual return */

typedef struct lidarwx_task_config {
  uint32_t status_can_id;      /* default 0x5A0 */
  uint32_t diagnostics_can_id; /* default 0x5A1 */
  uint32_t quantities_can_id;  /* default 0x5A2 */
  uint8_t extended_can_ids;    /* 1: 29-bit identifiers; default 0 */
  uint16_t status_data_id;     /* E2E Profile 1 Data IDs; defaults 0x05A0, 0x05A1, 0x05A2 */
  uint16_t diagnostics_data_id;
  uint16_t quantities_data_id;
  int64_t status_cycle_us;          /* default 100000 */
  int64_t diagnostics_cycle_us;     /* one page per cycle; default 100000 */
  int64_t sensor_timeout_us;        /* no packet for this long: SENSOR_TIMEOUT; default 500000 */
  uint8_t send_status_at_frame_end; /* 1: status right after each revolution; default 0 */
  uint8_t reorder_depth;            /* 0..LIDARWX_MAX_REORDER_DEPTH packets; default 2 */
  uint16_t max_datagrams_per_step;  /* polled per step, 1..1024; default 32 */
  int64_t host_time_offset_us;      /* added to receive times for frame times only; default 0 */
} lidarwx_task_config_t;

/* Fills *config with the defaults above. */
void lidarwx_task_config_default(lidarwx_task_config_t* config);

/* sizeof the C++ task with the observer slot: the part of LIDARWX_TASK_STORAGE_SIZE in use. */
size_t lidarwx_task_required_size(void);

/* Constructs the task with a configuration (NULL: the defaults) and a model (NULL: none;
 * the task then reports MODEL_MISMATCH). The pipeline takes the model's ROI and counting.
 * LIDARWX_INVALID_ARGUMENT for a null task or a configuration out of range: the task is
 * then not initialised. May be called again to reset. */
int lidarwx_task_init(lidarwx_task_t* task, const lidarwx_task_config_t* config,
                      const lidarwx_model_t* model);

/* Hands one UDP payload received at received_us (monotonic) to the task; frames it
 * completes are classified at once, the next step reports and sends. */
int lidarwx_task_feed(lidarwx_task_t* task, const uint8_t* data, size_t size, int64_t received_us);

/* One CAN frame: 11- or 29-bit identifier without flag bits. */
typedef struct lidarwx_can_frame {
  uint32_t id;
  uint8_t extended;
  uint8_t dlc;
  uint8_t data[8];
} lidarwx_can_frame_t;

/* What a send callback answers. */
#define LIDARWX_CAN_QUEUED 0 /* accepted by the controller or its queue */
#define LIDARWX_CAN_BUSY 1   /* no transmit mailbox available: offered again next step */
#define LIDARWX_CAN_FAILED 2 /* lost (bus-off, controller down): counted, not retried */

/* Must return at once. Any other value than the three above counts as FAILED. */
typedef int (*lidarwx_can_send_fn)(void* context, const lidarwx_can_frame_t* frame);
/* Copies the next pending datagram into buffer (capacity bytes), sets *size and
 * *received_us and returns 1; returns 0 at once when none is pending. A datagram longer
 * than capacity must be dropped by the driver, never truncated. */
typedef int (*lidarwx_datagram_poll_fn)(void* context, uint8_t* buffer, size_t capacity,
                                        size_t* size, int64_t* received_us);

typedef struct lidarwx_step_report {
  uint16_t datagrams; /* polled this step or fed since the last */
  uint16_t frames_completed;
  uint16_t frames_classified;
  uint8_t frames_sent; /* CAN frames the send callback queued */
  uint8_t send_busy;
  uint8_t send_failed;
  uint8_t datagram_budget_exhausted; /* polling stopped at max_datagrams_per_step */
} lidarwx_step_report_t;

/* One cycle at now_us: polls up to max_datagrams_per_step datagrams (poll may be NULL:
 * fed datagrams only), updates the status, encodes due frames and hands them to send.
 * report may be NULL. LIDARWX_INVALID_ARGUMENT for an uninitialised task or a null send. */
int lidarwx_task_step(lidarwx_task_t* task, int64_t now_us, lidarwx_datagram_poll_fn poll,
                      void* poll_context, lidarwx_can_send_fn send, void* send_context,
                      lidarwx_step_report_t* report);

/* The executive missed n deadlines (sent in the diagnostics). */
int lidarwx_task_note_deadline_miss(lidarwx_task_t* task, uint32_t n);
/* The owner reports (1) or clears (0) an internal fault: state FAULT. */
int lidarwx_task_set_fault(lidarwx_task_t* task, int fault);

/* System states and weather classes, as on CAN (docs/can.md). */
#define LIDARWX_STATE_INIT 0
#define LIDARWX_STATE_VALID 1
#define LIDARWX_STATE_DEGRADED_INPUT 2
#define LIDARWX_STATE_SENSOR_TIMEOUT 3
#define LIDARWX_STATE_MODEL_MISMATCH 4
#define LIDARWX_STATE_FAULT 5
#define LIDARWX_WEATHER_CLEAR 0
#define LIDARWX_WEATHER_RAIN 1
#define LIDARWX_WEATHER_FOG 2
#define LIDARWX_WEATHER_NOT_ASSESSABLE 3

/* The status the next status frame carries. */
typedef struct lidarwx_weather_status {
  uint8_t state;           /* LIDARWX_STATE_* */
  uint8_t valid;           /* 1: weather is an established class */
  uint8_t weather;         /* LIDARWX_WEATHER_*; meaningful when valid or NOT_ASSESSABLE */
  uint16_t confidence_q16; /* smoothed probability of weather, Q0.16 */
  uint8_t mor_available;
  int32_t mor_m; /* meteorological optical range, m */
  uint8_t mor_interval_available;
  int32_t mor_low_m; /* 10th..90th percentile interval */
  int32_t mor_high_m;
  uint8_t rain_rate_available;
  uint16_t rain_rate_q8; /* mm/h, Q8.8 */
  uint8_t rain_interval_available;
  uint16_t rain_low_q8;
  uint16_t rain_high_q8;
  uint16_t loss_permille; /* packet loss over the quality window */
} lidarwx_weather_status_t;

int lidarwx_task_status(const lidarwx_task_t* task, lidarwx_weather_status_t* out);

/* The task's own counters (lidarwx::TaskCounters): monotonic, saturating. */
typedef struct lidarwx_task_counters {
  uint32_t steps, datagrams, frames, frames_classified, status_frames_sent, diagnostics_frames_sent,
      quantities_frames_sent, send_busy, send_failed, frames_superseded, missed_slots,
      datagram_budget_exhausted, deadline_misses, model_mismatch_frames;
} lidarwx_task_counters_t;

/* Either pointer may be NULL. */
int lidarwx_task_read_counters(const lidarwx_task_t* task, lidarwx_counters_t* decode,
                               lidarwx_task_counters_t* counters);

/* One frame as the task saw it when the pipeline completed it: its features and, when a
 * usable model classified it, the fixed-point decision (for logs and replay tests). */
#define LIDARWX_FEATURE_COUNT 49 /* lidarwx::kFeatureCount, docs/features.md order */
#define LIDARWX_CLASS_COUNT 3    /* clear, rain, fog */
typedef struct lidarwx_frame_result {
  uint32_t index; /* 0, 1, 2 ... in emission order */
  int64_t start_time_us;
  int64_t end_time_us;
  uint32_t packets;
  uint32_t missing_packets;
  uint32_t coverage_cdeg;
  uint8_t complete;
  uint8_t classified;                    /* 0: no usable model for it; the decision fields are 0 */
  uint64_t feature_valid_mask;           /* bit f: feature f defined */
  double feature[LIDARWX_FEATURE_COUNT]; /* 0.0 where not valid */
  int32_t feature_q[LIDARWX_FEATURE_COUNT]; /* as the model quantised them */
  uint8_t weather;        /* LIDARWX_WEATHER_CLEAR/RAIN/FOG: the largest score, assessable or not */
  uint8_t assessable;     /* 0: the novelty check found the frame unlike the training data */
  uint8_t novelty_reason; /* lidarwx::NoveltyReason; 0: none */
  uint8_t novelty_feature;      /* the feature that contributed most */
  int32_t novelty_distance_q16; /* min over the classes of d^2, Q16.16 */
  uint16_t confidence_q16;
  uint16_t probability_q16[LIDARWX_CLASS_COUNT];
  int64_t score_q32[LIDARWX_CLASS_COUNT]; /* margins, Q32.32 */
  int32_t mor_m;
  int32_t mor_low_m;
  int32_t mor_high_m;
  uint16_t rain_rate_q8;
  uint16_t rain_low_q8;
  uint16_t rain_high_q8;
  uint8_t saturated_features;
} lidarwx_frame_result_t;

/* Called inside lidarwx_task_feed or lidarwx_task_step for every frame completed, after its
 * classification; *frame (on the stack of that call) is valid during the call only. Must
 * return at once and must not call the task. */
typedef void (*lidarwx_frame_observer_fn)(void* context, const lidarwx_frame_result_t* frame);

/* Sets (NULL: removes) the task's frame observer. lidarwx_task_init removes it. */
int lidarwx_task_set_frame_observer(lidarwx_task_t* task, lidarwx_frame_observer_fn observer,
                                    void* context);

#ifdef __cplusplus
}
#endif

#endif /* LIDARWX_LIDARWX_TASK_H */
