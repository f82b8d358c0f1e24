// Bare-metal Cortex-M7 example of the sensor pipeline alone (lidarwx_c.h), for comparison
// with the whole task (m7_example.cpp): what the features cost without the model, status
// and CAN. Linked with --gc-sections, so `arm-none-eabi-size` on the image is the
// footprint of the pipeline.
// A real firmware would take datagrams from its Ethernet driver instead of synthesising.
#include <cstddef>
#include <cstdint>

#include "lidarwx/lidarwx_c.h"
#include "lidarwx/vlp16_packet.hpp"

namespace vlp16 = lidarwx::vlp16;

// Volatile sinks: the results must look used, or the optimiser drops the whole pipeline.
volatile std::uint32_t g_frames = 0;
volatile std::uint32_t g_coverage_cdeg = 0;
volatile std::uint64_t g_valid_mask = 0;
volatile double g_features[LIDARWX_FEATURE_COUNT];

namespace {

lidarwx_sensor_t g_sensor;  // in .bss: the library's whole working memory
std::uint8_t g_packet[vlp16::kDataPacketSize];

// A plausible strongest-return VLP-16 packet at 600 rpm: 12 blocks ~40 cdeg apart,
// every return 5 m away, so frames really close at the cut azimuth.
void synthesise(std::uint16_t azimuth_cdeg, std::uint32_t timestamp_us) {
  for (std::size_t b = 0; b < vlp16::kBlocksPerPacket; ++b) {
    std::uint8_t* block = g_packet + b * vlp16::kBlockSize;
    vlp16::write_u16(block, vlp16::kBlockFlag);
    vlp16::write_u16(block + 2, static_cast<std::uint16_t>((azimuth_cdeg + b * 40U) % 36000U));
    for (std::size_t r = 0; r < vlp16::kRecordsPerBlock; ++r) {
      std::uint8_t* record = block + 4 + r * vlp16::kRecordSize;
      vlp16::write_u16(record, 2500U);  // 2 mm units
      record[2] = 10U;                  // reflectivity
    }
  }
  vlp16::write_u32(g_packet + vlp16::kTimestampOffset, timestamp_us);
  g_packet[vlp16::kReturnModeOffset] = static_cast<std::uint8_t>(vlp16::ReturnMode::strongest);
  g_packet[vlp16::kProductOffset] = static_cast<std::uint8_t>(vlp16::ProductId::vlp16);
}

}  // namespace

int main() {
  if (lidarwx_sensor_init(&g_sensor) != LIDARWX_OK) {
    for (;;) {
    }
  }
  std::uint32_t azimuth_cdeg = 0;
  std::uint32_t timestamp_us = 0;
  for (;;) {
    synthesise(static_cast<std::uint16_t>(azimuth_cdeg), timestamp_us);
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
    azimuth_cdeg = (azimuth_cdeg + 12U * 40U) % 36000U;
    timestamp_us = (timestamp_us + 1327U) % vlp16::kMicrosecondsPerHour;  // 12 x 110.6 us
  }
}
