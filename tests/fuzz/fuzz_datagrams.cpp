// libFuzzer target: arbitrary bytes as a stream of UDP payloads into the pipeline, and as
// captured link-layer frames into the capture parser. Built with ASan and UBSan (preset
// "fuzz"): any out-of-bounds access, overflow or undefined shift is a crash.
#include <cstddef>
#include <cstdint>

#include "lidarwx/linux/capture_reader.hpp"
#include "lidarwx/sensor_pipeline.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static lidarwx::SensorPipeline pipeline;
  static lidarwx::PointBuffer<lidarwx::vlp16::kMaxReturnsPerPacket> points;
  if (size == 0) {
    return 0;
  }
  // The first byte picks the configuration, so every mode and counting is reached.
  const std::uint8_t selector = data[0];
  lidarwx::PipelineConfig config;
  config.return_mode = static_cast<lidarwx::vlp16::ReturnModeSetting>(selector % 4U);
  config.dual_counting = (selector & 4U) != 0U ? lidarwx::DualCounting::distinct
                                               : lidarwx::DualCounting::paper;
  config.sensor = (selector & 8U) != 0U ? lidarwx::SensorModel::vlp16
                                        : lidarwx::SensorModel::unknown;
  config.max_packets_per_frame = static_cast<std::uint16_t>(1U + (selector >> 4U) * 60U);
  config.roi = lidarwx::RoiBox{-200000, 200000, -200000, 200000, -200000, 200000, 0};
  // Bits 5 and 6 share their use with max_packets_per_frame: the reorder window's depth.
  config.reorder_depth =
      static_cast<std::uint8_t>((selector >> 5U) % (lidarwx::kMaxReorderDepth + 1U));
  if (pipeline.configure(config) != lidarwx::Status::ok) {
    return 0;
  }
  ++data;
  --size;
  // Whole packets first; the tail is one short datagram.
  while (size > 0) {
    const std::size_t n = size >= 1206 ? 1206 : size;
    points.clear();
    const lidarwx::DatagramOutcome o =
        pipeline.process_datagram(data, n, 1700000000000000LL, (selector & 16U) ? &points : nullptr);
    for (std::uint8_t i = 0; i < o.frames_completed; ++i) {
      const auto& f = pipeline.completed_frame(i).features;
      for (double v : f.value) {
        if (v != v) {
          __builtin_trap();  // a NaN feature is a bug
        }
      }
    }
    data += n;
    size -= n;
  }
  for (int k = 0; k <= lidarwx::kMaxReorderDepth + 1 && pipeline.flush() > 0; ++k) {
    if (k == lidarwx::kMaxReorderDepth + 1) {
      __builtin_trap();  // flush() must run dry: the held packets, then the open frame
    }
  }
  return 0;
}
