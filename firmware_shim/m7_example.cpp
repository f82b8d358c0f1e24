// Bare-metal Cortex-M7 example: what a firmware task does with the C task API, with the
// shipped strongest-return model. Linked with --gc-sections, so `arm-none-eabi-size` on the
// image is the real footprint of the product's job: decoder, ROI features, fixed-point
// model with its novelty check, status tracker, E2E CAN encoding and the cyclic task.
// A real firmware takes datagrams from its Ethernet driver and its time from a timer, and
// hands the frames to its CAN driver, instead of synthesising and sinking them here.
#include <cstddef>
#include <cstdint>

#include "lidarwx/lidarwx_task.h"
#include "lidarwx/vlp16_packet.hpp"
#include "m7_synthetic_packet.hpp"

namespace vlp16 = lidarwx::vlp16;

// Volatile sinks: the results must look used, or the optimiser drops the whole task.
volatile std::uint32_t g_can_frames = 0;
volatile std::uint32_t g_last_can_id = 0;
volatile std::uint8_t g_last_can_data[8];
volatile std::uint8_t g_state = 0;
volatile std::uint8_t g_weather = 0;

namespace {

lidarwx_task_t g_task;  // in .bss: the library's whole working memory
std::uint8_t g_packet[vlp16::kDataPacketSize];

// The CAN driver's transmit call: here, a volatile sink.
int can_send(void* /*context*/, const lidarwx_can_frame_t* frame) {
  g_can_frames = g_can_frames + 1U;
  g_last_can_id = frame->id;
  for (std::size_t i = 0; i < 8U; ++i) {
    g_last_can_data[i] = frame->data[i];
  }
  return LIDARWX_CAN_QUEUED;
}

}  // namespace

int main() {
  if (lidarwx_task_init(&g_task, nullptr, lidarwx_model_vlp16_strongest()) != LIDARWX_OK) {
    for (;;) {
    }
  }
  std::uint32_t azimuth_cdeg = 0;
  std::uint32_t timestamp_us = 0;
  std::int64_t now_us = 0;
  for (;;) {
    // One 10 ms cycle: the ~7.5 datagrams a VLP-16 sends in it, then the step.
    for (int k = 0; k < 8; ++k) {
      lidarwx::m7_example::synthesise(g_packet, static_cast<std::uint16_t>(azimuth_cdeg),
                                      timestamp_us);
      (void)lidarwx_task_feed(&g_task, g_packet, sizeof g_packet, now_us);
      azimuth_cdeg = (azimuth_cdeg + lidarwx::m7_example::kPacketAzimuthStepCdeg) % 36000U;
      timestamp_us =
          (timestamp_us + lidarwx::m7_example::kPacketPeriodUs) % vlp16::kMicrosecondsPerHour;
      now_us += lidarwx::m7_example::kPacketPeriodUs;
    }
    (void)lidarwx_task_step(&g_task, now_us, nullptr, nullptr, can_send, nullptr, nullptr);
    lidarwx_weather_status_t status;
    if (lidarwx_task_status(&g_task, &status) == LIDARWX_OK) {
      g_state = status.state;
      g_weather = status.weather;
    }
  }
}
