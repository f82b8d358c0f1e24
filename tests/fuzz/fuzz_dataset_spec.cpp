// libFuzzer target: arbitrary bytes as a dataset spec (TOML, tools/data/datasets/*.toml) for
// `lidarwx dataset build`. The loader must answer true or false with a message, never crash.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "lidarwx/sim/dataset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  lidarwx::sim::DatasetSpec spec;
  std::string error;
  if (!lidarwx::sim::parse_dataset_spec(text, "/fuzz/spec.toml", &spec, &error)) {
    if (error.empty()) {
      __builtin_trap();  // a refusal must say why
    }
    return 0;
  }
  if (spec.name.empty() || spec.modes.empty() || spec.conditions.empty() ||
      spec.sources.empty()) {
    __builtin_trap();  // accepted without a required part
  }
  for (const lidarwx::sim::DatasetSource& s : spec.sources) {
    if (!s.scene.empty() && s.frames == 0) {
      __builtin_trap();
    }
  }
  return 0;
}
