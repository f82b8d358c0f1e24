// The replay driver's port on QEMU's mps2-an500 (Cortex-M7): text through Arm semihosting
// (SYS_WRITE0), the CMSDK APB timer 0 at 0x40000000 clocked by the 25 MHz SYSCLK, and the
// stack region startup_mps2.S painted before anything ran.
#include <cstddef>
#include <cstdint>

#include "replay_port.hpp"

extern "C" {
// startup_mps2.S: one semihosting call (bkpt 0xab), and the calibration loop.
int lidarwx_semihost(int op, const void* arg);
void lidarwx_spin(std::uint32_t n);
// mps2_an500.ld: the stack region, painted with kStackPaint words by the reset handler.
extern std::uint32_t __stack_bottom[];  // NOLINT: linker symbols
extern std::uint32_t __stack_top[];     // NOLINT: linker symbols
}

namespace lidarwx::replay {
namespace {

constexpr int kSysWrite0 = 0x04;
constexpr std::uint32_t kStackPaint = 0xA5A5A5A5U;  // startup_mps2.S paints this
constexpr std::uintptr_t kTimer0 = 0x40000000U;     // CMSDK APB timer 0
constexpr std::uint32_t kSysclkHz = 25000000U;      // QEMU's mps2 SYSCLK

volatile std::uint32_t& timer_reg(std::uintptr_t offset) {
  return *reinterpret_cast<volatile std::uint32_t*>(kTimer0 + offset);
}

bool g_timer_started = false;

}  // namespace

void port_write(const char* text, std::size_t n) {
  // SYS_WRITE0 prints up to a NUL: chunks through a small terminated buffer.
  char chunk[129];
  std::size_t done = 0;
  while (done < n) {
    std::size_t k = 0;
    for (; k < sizeof chunk - 1U && done + k < n; ++k) {
      chunk[k] = text[done + k];
    }
    chunk[k] = '\0';
    (void)lidarwx_semihost(kSysWrite0, chunk);
    done += k;
  }
}

bool port_can_measure() { return true; }

std::uint32_t port_ticks() {
  if (!g_timer_started) {  // a down counter that wraps over the whole 32-bit range
    timer_reg(0x0) = 0U;
    timer_reg(0x8) = 0xFFFFFFFFU;  // RELOAD
    timer_reg(0x4) = 0xFFFFFFFFU;  // VALUE
    timer_reg(0x0) = 1U;           // CTRL: enable, no interrupt
    g_timer_started = true;
  }
  return 0xFFFFFFFFU - timer_reg(0x4);
}

std::uint32_t port_ns_per_tick() { return 1000000000U / kSysclkHz; }

void port_spin(std::uint32_t n) { lidarwx_spin(n); }

std::size_t port_stack_used() {
  const std::uint32_t* p = __stack_bottom;
  while (p < __stack_top && *p == kStackPaint) {  // bounded by the region
    ++p;
  }
  return static_cast<std::size_t>(__stack_top - p) * sizeof(std::uint32_t);
}

std::size_t port_stack_size() {
  return static_cast<std::size_t>(__stack_top - __stack_bottom) * sizeof(std::uint32_t);
}

}  // namespace lidarwx::replay

// The fault vectors: say so and stop QEMU with a failure.
extern "C" void lidarwx_fault(void) {
  static const char text[] = "lidarwx replay: FAULT (hard fault or other exception)\n";
  lidarwx::replay::port_write(text, sizeof text - 1U);
  // SYS_EXIT, ADP_Stopped_RunTimeErrorUnknown: QEMU exits with status 1.
  (void)lidarwx_semihost(0x18, reinterpret_cast<const void*>(0x20023U));
  for (;;) {
  }
}

// After main: SYS_EXIT with ApplicationExit (QEMU exits 0) or an error reason (exits 1).
extern "C" void lidarwx_exit(int code) {
  const std::uintptr_t reason = code == 0 ? 0x20026U : 0x20023U;
  (void)lidarwx_semihost(0x18, reinterpret_cast<const void*>(reason));
  for (;;) {
  }
}

// newlib's __libc_init_array calls these; the image has no crti/crtn (-nostartfiles).
extern "C" void _init(void) {}  // NOLINT: the name newlib calls
extern "C" void _fini(void) {}  // NOLINT: the name newlib calls
