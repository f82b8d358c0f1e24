// libFuzzer target: arbitrary bytes as the frames.csv that `lidarwx train` and `eval` read.
// The reader must answer true or false with a message, never read outside a row.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "lidarwx/train/training.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  std::vector<lidarwx::train::Frame> frames;
  std::string error;
  if (!lidarwx::train::read_frames(in, "fuzz.csv", &frames, &error) && error.empty()) {
    __builtin_trap();  // a refusal must say why
  }
  return 0;
}
