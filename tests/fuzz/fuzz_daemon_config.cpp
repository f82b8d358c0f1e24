// libFuzzer target: arbitrary bytes as the lidarwxd TOML configuration (docs/daemon.md).
// Whatever the text, the loader answers true or false with a message; a configuration it
// accepts must pass the range checks and give a task configuration.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  lidarwx::daemon::DaemonConfig config;
  std::string error;
  if (!lidarwx::daemon::load_config_text(text, "fuzz.toml", &config, &error)) {
    if (error.empty()) {
      __builtin_trap();  // a refusal must say why
    }
    return 0;
  }
  if (!lidarwx::daemon::validate_config(config, &error)) {
    __builtin_trap();  // accepted, yet out of range
  }
  (void)lidarwx::daemon::task_config(config);
  return 0;
}
