// LIDARWX_ASSERT(condition): an internal invariant that no input can break: a branch that is
// unreachable by construction, an index a caller must keep in range (completed_frame(i)).
// Data faults are never asserted: they are counted (status.hpp).
//
// On when LIDARWX_ENABLE_ASSERTS is defined: the build does so for tests, fuzzers and the
// sanitized builds (CMake option LIDARWX_ASSERTS), so a broken invariant stops the run
// there. Off by default in device builds: the condition is not evaluated and costs nothing,
// and the code after it still handles the case safely.
//
// Backend, per platform at compile time: a failure expands to
// LIDARWX_ASSERT_FAILED(file, line, expression). The default traps (__builtin_trap: a
// breakpoint or undefined-instruction fault on a microcontroller, SIGILL on a host, where
// the sanitizers and GoogleTest death tests report it). Firmware that logs faults defines
// LIDARWX_ASSERT_FAILED to its own handler, which must not return.
#pragma once

#ifndef LIDARWX_ASSERT_FAILED
#define LIDARWX_ASSERT_FAILED(file, line, expression) __builtin_trap()
#endif

#if defined(LIDARWX_ENABLE_ASSERTS)
#define LIDARWX_ASSERT(condition)     \
  ((condition) ? static_cast<void>(0) \
               : static_cast<void>(LIDARWX_ASSERT_FAILED(__FILE__, __LINE__, #condition)))
#else
#define LIDARWX_ASSERT(condition) static_cast<void>(sizeof(condition))
#endif
