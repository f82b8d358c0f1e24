// The replay driver's port on a hosted target (Linux on x86-64 or aarch64): text to stdout,
// no timer, no painted stack (the measure pass is the bare-metal image's).
#include <unistd.h>

#include <cstddef>
#include <cstdint>

#include "replay_port.hpp"

namespace lidarwx::replay {

void port_write(const char* text, std::size_t n) {
  std::size_t done = 0;
  for (int attempts = 0; done < n && attempts < 1000; ++attempts) {  // short writes
    const ssize_t w = ::write(STDOUT_FILENO, text + done, n - done);
    if (w <= 0) {
      return;
    }
    done += static_cast<std::size_t>(w);
  }
}

bool port_can_measure() { return false; }
std::uint32_t port_ticks() { return 0; }
std::uint32_t port_ns_per_tick() { return 0; }
void port_spin(std::uint32_t /*n*/) {}
std::size_t port_stack_used() { return 0; }
std::size_t port_stack_size() { return 0; }

}  // namespace lidarwx::replay
