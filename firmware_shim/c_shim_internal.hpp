// What the C API's translation units share: the model handle and the counter copy.
#pragma once

#include <new>  // device-code-ok: placement new and std::launder only, never the heap

#include "lidarwx/lidarwx_c.h"
#include "lidarwx/lidarwx_task.h"
#include "lidarwx/sensor_pipeline.hpp"
#include "lidarwx/weather_model.hpp"

/// The C handle of a model: a pointer to its compiled image in flash.
struct lidarwx_model {
  const lidarwx::CompiledModel* image;
};

namespace lidarwx::c_shim {

/// Constructs a T in a C struct's storage bytes, over any earlier one: callers assert that T
/// is trivially destructible, so the old object needs no destructor call.
template <typename T>
T* construct_in(unsigned char* bytes) {
  return ::new (static_cast<void*>(bytes)) T;  // device-code-ok: placement new, no heap
}

/// The C++ object constructed in a C struct's storage bytes. Via void*: a char* -> T* cast
/// would trip -Wcast-align on strict-alignment targets.
template <typename T>
T* object_in(unsigned char* bytes) {
  return std::launder(static_cast<T*>(static_cast<void*>(bytes)));
}
template <typename T>
const T* object_in(const unsigned char* bytes) {
  return std::launder(static_cast<const T*>(static_cast<const void*>(bytes)));
}

/// Field by field: both structs are generated from decode_counter_list.h, and the C
/// layout stays C's own.
inline void copy_counters(const DecodeCounters& c, lidarwx_counters_t* out) {
#define LIDARWX_COPY_COUNTER(name) out->name = c.name;
#define LIDARWX_COPY_CHECK(name, text) out->name = c.name;
  LIDARWX_DECODE_COUNTERS(LIDARWX_COPY_COUNTER, LIDARWX_COPY_CHECK)
#undef LIDARWX_COPY_CHECK
#undef LIDARWX_COPY_COUNTER
}

}  // namespace lidarwx::c_shim
