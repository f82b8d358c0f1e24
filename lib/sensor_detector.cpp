#include "lidarwx/sensor_detector.hpp"

namespace lidarwx {
namespace {

constexpr std::uint64_t kVlp16BlockNs = vlp16::kBlockNs;  // 110 592 ns
constexpr std::uint64_t kHdl32eBlockNs = 46080;

bool within_ten_percent(std::uint64_t measured, std::uint64_t expected) {
  const std::uint64_t diff = measured > expected ? measured - expected : expected - measured;
  return diff * 10U <= expected;
}

}  // namespace

SensorModel SensorDetector::observe(std::uint8_t product_byte, std::uint32_t timestamp_us,
                                    std::uint32_t azimuth_groups) {
  if (decided_ != SensorModel::unknown) {
    return decided_;
  }
  switch (static_cast<vlp16::ProductId>(product_byte)) {
    case vlp16::ProductId::vlp16: decided_ = SensorModel::vlp16; return decided_;
    case vlp16::ProductId::puck_hires: decided_ = SensorModel::puck_hires; return decided_;
    case vlp16::ProductId::vlp32ab:
    case vlp16::ProductId::vlp32c: decided_ = SensorModel::unsupported; return decided_;
    case vlp16::ProductId::hdl32e: break;  // or early VLP-16 firmware: time it
  }
  if (have_previous_ && azimuth_groups > 0U) {
    const std::uint64_t dt_us =
        (std::uint64_t{timestamp_us} + vlp16::kMicrosecondsPerHour - previous_timestamp_us_) %
        vlp16::kMicrosecondsPerHour;
    const std::uint64_t group_ns = dt_us * 1000U / azimuth_groups;
    SensorModel guess = SensorModel::unknown;
    if (within_ten_percent(group_ns, kVlp16BlockNs)) {
      guess = SensorModel::vlp16;
    } else if (within_ten_percent(group_ns, kHdl32eBlockNs)) {
      guess = SensorModel::hdl32e;
    }
    if (guess != SensorModel::unknown && guess == candidate_) {
      ++votes_;
    } else {
      candidate_ = guess;
      votes_ = guess == SensorModel::unknown ? 0U : 1U;
    }
    if (votes_ >= kVotesNeeded) {
      decided_ = candidate_;
    }
  }
  previous_timestamp_us_ = timestamp_us;
  have_previous_ = true;
  return decided_;
}

}  // namespace lidarwx
