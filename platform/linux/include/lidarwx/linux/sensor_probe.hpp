// Sensor-model detection for a recording on the host. The device detects the model from
// the live stream (SensorDetector) and skips the packets it needs to decide; a host with the
// whole file reads ahead instead, so no packet is lost.
#pragma once

#include <string>

#include "lidarwx/linux/capture_reader.hpp"
#include "lidarwx/sensor_model.hpp"

namespace lidarwx::host {

/// The model of a recording from its first (at most 200) datagrams; unknown when the file
/// cannot be read or the packets do not decide it.
SensorModel detect_sensor_model(const std::string& path, const CaptureOptions& capture);

}  // namespace lidarwx::host
