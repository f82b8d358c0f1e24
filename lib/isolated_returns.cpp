#include "lidarwx/isolated_returns.hpp"

namespace lidarwx {

IsolatedReturnCounts IsolatedReturnCounter::counts() const {
  IsolatedReturnCounts out = counts_;
  for (std::size_t set = 0; set < kIsolationEchoSets; ++set) {
    for (const Pending& p : pending_[set]) {
      out.count[set][p.bin] += p.unconfirmed;
    }
  }
  return out;
}

}  // namespace lidarwx
