#include "lidarwx/sim/sensor_optics.hpp"

#include <array>
#include <cmath>
#include <limits>

namespace lidarwx::sim {

namespace {

constexpr std::size_t kNoiseLevels = 4096;

// exp(sigma * z) at the 4096 mid-quantiles of the standard normal: the lognormal threshold
// noise drawn with one random integer and one table read instead of log, cos and exp
// (a 12-bit quantised normal; the tails beyond +-3.6 sigma are cut). Rebuilt per thread
// only when sigma changes.
const std::array<double, kNoiseLevels>& noise_factors(double sigma) {
  thread_local double cached_sigma = std::numeric_limits<double>::quiet_NaN();
  thread_local std::array<double, kNoiseLevels> table{};
  if (!(sigma == cached_sigma)) {
    for (std::size_t i = 0; i < kNoiseLevels; ++i) {
      const double u = (static_cast<double>(i) + 0.5) / static_cast<double>(kNoiseLevels);
      double lo = -10.0;
      double hi = 10.0;
      for (int it = 0; it < 64; ++it) {  // bisection on the normal CDF
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < u ? lo : hi) = mid;
      }
      table[i] = std::exp(sigma * 0.5 * (lo + hi));
    }
    cached_sigma = sigma;
  }
  return table;
}

}  // namespace

bool SensorOptics::detected(double intensity, double range_m, Rng& rng) const {
  if (range_m <= overlap_start_m || range_m > max_range_m || intensity <= 0.0) {
    return false;
  }
  const double effective = intensity * overlap(range_m);
  const double factor = noise_factors(noise_sigma)[rng.next_u64() >> 52U];
  return effective >= threshold(range_m) * factor;
}

}  // namespace lidarwx::sim
