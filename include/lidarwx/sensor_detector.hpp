// Sensor-model auto-detection, a help only: a configured model always wins.
//
// The product byte is not enough (early VLP-16 firmware sends 0x21, the HDL-32E code), so
// for 0x21, 0x00 and unknown bytes the detector times consecutive packets: a VLP-16 block
// (two 16-laser sequences) lasts 110.592 us, an HDL-32E block 46.08 us. Three consecutive
// packet pairs agreeing within 10 % decide.
#pragma once

#include <cstdint>

#include "lidarwx/sensor_model.hpp"
#include "lidarwx/vlp16_packet.hpp"

namespace lidarwx {

class SensorDetector {
 public:
  static constexpr std::uint32_t kVotesNeeded = 3;

  void reset() { *this = SensorDetector{}; }

  /// Feeds one packet that passed check_data_packet(). Returns the model once decided,
  /// SensorModel::unknown while undecided. Time: O(1).
  SensorModel observe(std::uint8_t product_byte, std::uint32_t timestamp_us,
                      std::uint32_t azimuth_groups);

  SensorModel decided() const { return decided_; }

 private:
  SensorModel decided_ = SensorModel::unknown;
  SensorModel candidate_ = SensorModel::unknown;
  std::uint32_t votes_ = 0;
  std::uint32_t previous_timestamp_us_ = 0;
  bool have_previous_ = false;
};

}  // namespace lidarwx
