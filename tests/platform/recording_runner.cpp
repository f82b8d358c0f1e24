// Host test support: recordings read by the host platform layer (libpcap) and run through a
// pipeline with the device test support's steps (support/pipeline_runner.hpp).
#include <gtest/gtest.h>

#include "lidarwx/linux/capture_reader.hpp"
#include "support/pipeline_runner.hpp"

namespace lidarwx::test {

RunOutput run_recording(SensorPipeline& pipeline, const std::string& name, bool collect_points) {
  RunOutput out;
  std::vector<host::RecordedDatagram> datagrams;
  std::string error;
  if (!host::read_recording(test_data_path(name), host::CaptureOptions{}, &datagrams, &error)) {
    ADD_FAILURE() << error;
    return out;
  }
  for (const host::RecordedDatagram& d : datagrams) {
    feed_datagram(pipeline, d.bytes.data(), d.bytes.size(), d.host_time_us, collect_points, out);
  }
  drain_pipeline(pipeline, out);
  return out;
}

}  // namespace lidarwx::test
