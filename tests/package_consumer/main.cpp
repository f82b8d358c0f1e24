// Decodes one synthetic packet through the installed library and its C API.
#include <cstdio>

#include "lidarwx/lidarwx_c.h"
#include "lidarwx/sensor_pipeline.hpp"
#include "lidarwx/vlp16_encoder.hpp"

int main() {
  static lidarwx::SensorPipeline pipeline;
  if (pipeline.configure(lidarwx::PipelineConfig{}) != lidarwx::Status::ok) {
    return 1;
  }
  static std::uint8_t packet[lidarwx::vlp16::kDataPacketSize];
  lidarwx::vlp16::init_data_packet(packet, lidarwx::vlp16::ReturnMode::strongest, 0x22, 1000);
  const lidarwx::DatagramOutcome out = pipeline.process_datagram(packet, sizeof packet, 0);
  static lidarwx_sensor_t sensor;
  const int init = lidarwx_sensor_init(&sensor);
  std::printf("decoded=%d c_api_init=%d\n", out.decoded ? 1 : 0, init);
  return out.decoded && init == 0 ? 0 : 1;
}
