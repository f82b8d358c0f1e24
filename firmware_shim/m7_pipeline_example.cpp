// Bare-metal Cortex-M7 example of the sensor pipeline alone (lidarwx_c.h), for comparison
// with the whole task (m7_example.cpp): what the features cost without the model, status
// and CAN. Linked with --gc-sections, so `arm-none-eabi-size` on the image is the
// footprint of the pipeline.
// A real firmware would take datagrams from its Ethernet driver instead of synthesising.
#include <cstddef>
#include <cstdint>

#include "lidarwx/lidarwx_c.h"
#include "lidarwx/vlp16_packet.hpp"
#include "m7_synthetic_packet.hpp"

namespace vlp16 = lidarwx::vlp16;

// Volatile sinks: the results must look used, or the optimiser drops the whole pipeline.
volatile std::uint32_t g_frames = 0;
volatile std::uint32_t g_coverage_cdeg = 0;
volatile std::uint64_t g_valid_mask = 0;
volatile double g_features[LIDARWX_FEATURE_COUNT];

namespace {

lidarwx_sensor_t g_sensor;  // in .bss: the library's whole working memory
std::uint8_t g_packet[vlp16::kDataPacketSize];

}  // namespace

int main() {
  if (lidarwx_sensor_init(&g_sensor) != LIDARWX_OK) {
    for (;;) {
    }
  }
  std::uint32_t azimuth_cdeg = 0;
  std::uint32_t timestamp_us = 0;
  for (;;) {
    lidarwx::m7_example::synthesise(g_packet, static_cast<std::uint16_t>(azimuth_cdeg),
                                    timestamp_us);
    const unsigned done =
        lidarwx_sensor_feed(&g_sensor, g_packet, sizeof g_packet, LIDARWX_NO_HOST_TIME);
    for (unsigned i = 0; i < done; ++i) {
      lidarwx_frame_t frame;
      if (lidarwx_sensor_frame(&g_sensor, i, &frame) == LIDARWX_OK) {
        g_frames = g_frames + 1U;
        g_coverage_cdeg = frame.coverage_cdeg;
        g_valid_mask = frame.valid_mask;
        for (std::size_t f = 0; f < LIDARWX_FEATURE_COUNT; ++f) {
          g_features[f] = frame.features[f];
        }
      }
    }
    azimuth_cdeg = (azimuth_cdeg + lidarwx::m7_example::kPacketAzimuthStepCdeg) % 36000U;
    timestamp_us =
        (timestamp_us + lidarwx::m7_example::kPacketPeriodUs) % vlp16::kMicrosecondsPerHour;
  }
}
