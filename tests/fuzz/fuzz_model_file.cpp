// libFuzzer target: arbitrary bytes as a .lwxm model file (docs/model-format.md). Each input
// is parsed as it is and, when it has the file's size, once more with its CRC made right, so
// the table checks behind the CRC are reached. A model that parses must serialise back to
// the same bytes and must classify extreme feature values without undefined behaviour.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include "lidarwx/crc32.hpp"
#include "lidarwx/weather_model.hpp"

namespace {

void check_model(const std::uint8_t* data, std::size_t size) {
  lidarwx::ModelIdentity identity;
  if (lidarwx::read_model_identity(data, size, &identity) != lidarwx::ModelCheck::ok) {
    identity = lidarwx::ModelIdentity{};  // parse_model must still refuse it cleanly
  }
  lidarwx::LinearWeatherModel model;
  if (lidarwx::parse_model(data, size, identity, &model) != lidarwx::ModelCheck::ok) {
    return;
  }
  if (!lidarwx::tables_in_range(model)) {
    __builtin_trap();  // parse_model accepted tables outside their documented ranges
  }
  static std::uint8_t again[lidarwx::kModelFileSize];
  std::size_t written = 0;
  if (lidarwx::serialize_model(model, identity, again, sizeof again, &written) !=
          lidarwx::Status::ok ||
      written != size || std::memcmp(again, data, size) != 0) {
    __builtin_trap();  // a parsed model must be its file, byte for byte
  }
  // Every feature at its extremes and all invalid (fill values): integer arithmetic only,
  // so UBSan sees any overflow or bad shift the accepted tables allow.
  for (const std::int32_t x : {std::numeric_limits<std::int32_t>::min(), std::int32_t{0},
                               std::numeric_limits<std::int32_t>::max()}) {
    lidarwx::QuantizedFeatures q;
    q.x_q.fill(x);
    (void)lidarwx::classify(q, model);
  }
  lidarwx::QuantizedFeatures fill;
  lidarwx::quantize_features(lidarwx::FeatureVector{}, model, fill, nullptr);
  (void)lidarwx::classify(fill, model);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  check_model(data, size);
  if (size == lidarwx::kModelFileSize) {
    static std::uint8_t fixed[lidarwx::kModelFileSize];
    std::memcpy(fixed, data, size);
    const std::uint32_t crc = lidarwx::crc32(fixed, size - 4U);
    for (unsigned k = 0; k < 4U; ++k) {
      fixed[size - 4U + k] = static_cast<std::uint8_t>(crc >> (8U * k));
    }
    check_model(fixed, size);
  }
  return 0;
}
