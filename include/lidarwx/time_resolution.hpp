// The sensor stamps packets with microseconds past the top of the hour. The library reads
// no clock: the caller passes a host time, and the hour nearest to it (+-30 min) is chosen.
#pragma once

#include <cstdint>

namespace lidarwx {

/// Sentinel for "no host time known": the packet's own top-of-hour value is used as is.
inline constexpr std::int64_t kNoHostTime = INT64_MIN;

/// Microseconds since the host epoch of a packet stamped `top_of_hour_us` (< 3.6e9)
/// and received at `host_time_us`. Time: O(1).
constexpr std::int64_t resolve_packet_time(std::uint32_t top_of_hour_us,
                                           std::int64_t host_time_us) {
  constexpr std::int64_t kHour = 3600000000LL;
  if (host_time_us == kNoHostTime) {
    return top_of_hour_us;
  }
  std::int64_t hour_start = (host_time_us / kHour) * kHour;
  if (host_time_us < 0 && hour_start != host_time_us) {
    hour_start -= kHour;  // floor for negative host times
  }
  std::int64_t t = hour_start + top_of_hour_us;
  if (t - host_time_us > kHour / 2) {
    t -= kHour;
  } else if (host_time_us - t > kHour / 2) {
    t += kHour;
  }
  return t;
}

}  // namespace lidarwx
