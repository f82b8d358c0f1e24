#include "lidarwx/isolated_returns.hpp"

#include "lidarwx/status.hpp"

namespace lidarwx {

std::size_t IsolatedReturnCounter::bin(const Pending& p) {
  const std::size_t r = p.distance_mm < kIsolationRangeEdgeMm[0]   ? 0U
                        : p.distance_mm < kIsolationRangeEdgeMm[1] ? 1U
                                                                   : 2U;
  const std::size_t i = p.intensity < kIsolationIntensityEdge[0]   ? 0U
                        : p.intensity < kIsolationIntensityEdge[1] ? 1U
                                                                   : 2U;
  return r * kIsolationIntensityBins + i;
}

void IsolatedReturnCounter::add_to_set(std::size_t set, const Point& p) {
  Pending& previous = pending_[set][p.laser % kMaxLasers];
  bool confirmed = false;
  if (previous.state != kEmpty) {
    constexpr std::uint32_t kTurn = 36000;
    const std::uint32_t gap = (std::uint32_t{p.azimuth_cdeg} + kTurn - previous.azimuth_cdeg) % kTurn;
    const std::uint32_t dd = p.distance_mm > previous.distance_mm
                                 ? p.distance_mm - previous.distance_mm
                                 : previous.distance_mm - p.distance_mm;
    confirmed = gap <= kMaxNeighbourGapCdeg && dd <= kRangeToleranceMm;
    // Not confirmed by this firing either: the previous return is settled as isolated.
    if (!confirmed && previous.state == kUnconfirmed) {
      count_up(counts_.count[set][bin(previous)]);
    }
  }
  previous.distance_mm = p.distance_mm;
  previous.azimuth_cdeg = p.azimuth_cdeg;
  previous.intensity = p.intensity;
  previous.state = confirmed ? kConfirmed : kUnconfirmed;
}

IsolatedReturnCounts IsolatedReturnCounter::counts() const {
  IsolatedReturnCounts out = counts_;
  for (std::size_t set = 0; set < kIsolationEchoSets; ++set) {
    for (const Pending& p : pending_[set]) {
      if (p.state == kUnconfirmed) {
        count_up(out.count[set][bin(p)]);
      }
    }
  }
  return out;
}

}  // namespace lidarwx
