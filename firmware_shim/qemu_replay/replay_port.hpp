// What the replay driver (replay_main.cpp) needs from the machine it runs on: text out, an
// exit, and on the target a timer and the painted stack. Two implementations: port_host.cpp
// (stdout, no timer) and port_mps2.cpp (QEMU mps2-an500: semihosting, CMSDK APB timer 0).
#pragma once

#include <cstddef>
#include <cstdint>

namespace lidarwx::replay {

/// Writes n bytes of text (no NUL inside) to the console.
void port_write(const char* text, std::size_t n);

/// The machine has a timer and a painted stack: the driver adds its measure pass.
bool port_can_measure();
/// Timer ticks since an arbitrary start, wrapping modulo 2^32 (0 without a timer).
std::uint32_t port_ticks();
/// Nanoseconds of virtual time per tick: under QEMU's -icount shift=0 one instruction
/// takes 1 ns, so ticks * this is instructions.
std::uint32_t port_ns_per_tick();
/// Runs a loop of exactly 2 * n + 2 instructions (calibration of the timer against icount).
void port_spin(std::uint32_t n);
/// Bytes of the painted stack region ever written, and its size.
std::size_t port_stack_used();
std::size_t port_stack_size();

}  // namespace lidarwx::replay
