// Clock reads for host code (the device library reads none): microseconds on a POSIX clock.
#pragma once

#include <time.h>

#include <cstdint>

#include "lidarwx/cyclic_io.hpp"

namespace lidarwx::host {

inline std::int64_t to_us(const timespec& ts) {
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

inline timespec from_us(std::int64_t us) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(us / 1000000);
  ts.tv_nsec = static_cast<long>((us % 1000000) * 1000);
  if (ts.tv_nsec < 0) {
    ts.tv_nsec += 1000000000L;
    ts.tv_sec -= 1;
  }
  return ts;
}

/// Microseconds on `clock` (CLOCK_MONOTONIC, CLOCK_REALTIME, ...).
inline std::int64_t clock_now_us(clockid_t clock) {
  timespec ts{};
  ::clock_gettime(clock, &ts);
  return to_us(ts);
}

/// The monotonic time base of the cyclic task (lidarwx::MonotonicUs).
inline MonotonicUs monotonic_now_us() { return clock_now_us(CLOCK_MONOTONIC); }

}  // namespace lidarwx::host
