/* The whole task driven from a C99 program, as C firmware would: three seconds of a
 * synthetic strongest-return VLP-16 stream fed into lidarwx_task_t with the shipped model,
 * a step every 10 ms, CAN frames counted in the send callback. Exit 0 when the task ran its
 * job: every datagram decoded, frames classified, status frames on the cycle. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "lidarwx/lidarwx_task.h"

enum { kPacketSize = 1206, kBlocks = 12, kBlockSize = 100, kRecords = 32 };

static void put_u16(uint8_t* p, uint16_t v) {
  p[0] = (uint8_t)(v & 0xFFU);
  p[1] = (uint8_t)(v >> 8);
}

static void put_u32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = (uint8_t)(v >> (8 * i));
}

/* Every return 10 m away (5000 x 2 mm), 12 blocks 40 cdeg apart, 600 rpm. */
static void synthesise(uint8_t* packet, uint32_t azimuth_cdeg, uint32_t timestamp_us) {
  memset(packet, 0, kPacketSize);
  for (int b = 0; b < kBlocks; ++b) {
    uint8_t* block = packet + b * kBlockSize;
    put_u16(block, 0xEEFFU);
    put_u16(block + 2, (uint16_t)((azimuth_cdeg + (uint32_t)b * 40U) % 36000U));
    for (int r = 0; r < kRecords; ++r) {
      put_u16(block + 4 + r * 3, 5000U);
      block[4 + r * 3 + 2] = 40U;
    }
  }
  put_u32(packet + 1200, timestamp_us);
  packet[1204] = 0x37; /* strongest return */
  packet[1205] = 0x22; /* VLP-16 */
}

typedef struct {
  unsigned status;
  unsigned other;
} can_log_t;

static int can_send(void* context, const lidarwx_can_frame_t* frame) {
  can_log_t* log = (can_log_t*)context;
  if (frame->id == 0x5A0U && frame->dlc == 8U) {
    ++log->status;
  } else {
    ++log->other;
  }
  return LIDARWX_CAN_QUEUED;
}

static lidarwx_task_t task;

int main(void) {
  if (lidarwx_task_required_size() > LIDARWX_TASK_STORAGE_SIZE) {
    fprintf(stderr, "task needs %zu bytes, storage has %d\n", lidarwx_task_required_size(),
            LIDARWX_TASK_STORAGE_SIZE);
    return 1;
  }
  if (lidarwx_task_init(&task, NULL, lidarwx_model_vlp16_strongest()) != LIDARWX_OK) {
    fprintf(stderr, "init failed\n");
    return 1;
  }
  uint8_t packet[kPacketSize];
  can_log_t log = {0U, 0U};
  uint32_t azimuth = 0U, stamp = 0U, fed = 0U;
  int64_t now = 1000000, next_packet = now;
  for (int step = 0; step < 300; ++step) {
    now += 10000;
    while (next_packet <= now) {
      synthesise(packet, azimuth, stamp);
      if (lidarwx_task_feed(&task, packet, sizeof packet, next_packet) != LIDARWX_OK) return 1;
      ++fed;
      azimuth = (azimuth + 480U) % 36000U;
      stamp += 1327U;
      next_packet += 1327;
    }
    if (lidarwx_task_step(&task, now, NULL, NULL, can_send, &log, NULL) != LIDARWX_OK) return 1;
  }
  lidarwx_counters_t decode;
  lidarwx_task_counters_t counters;
  lidarwx_weather_status_t status;
  if (lidarwx_task_read_counters(&task, &decode, &counters) != LIDARWX_OK ||
      lidarwx_task_status(&task, &status) != LIDARWX_OK) {
    return 1;
  }
  printf("c_task_from_c: fed %u datagrams, decoded %u, frames %u classified %u, status frames %u,"
         " other frames %u, state %u weather %u\n",
         fed, decode.data_packets, counters.frames, counters.frames_classified, log.status,
         log.other, status.state, status.weather);
  const int ok = decode.data_packets == fed && decode.wrong_size == 0U &&
                 counters.frames_classified >= 25U && log.status >= 29U && log.status <= 31U &&
                 log.other >= 58U && status.state == LIDARWX_STATE_VALID;
  return ok ? 0 : 1;
}
