#include "lidarwx/sim/sensor_variant.hpp"

#include <algorithm>
#include <cmath>

namespace lidarwx::sim {

const char* to_string(BeamLayout layout) {
  switch (layout) {
    case BeamLayout::vlp16: return "vlp16";
    case BeamLayout::hdl32e: return "hdl32e";
    case BeamLayout::hdl64e: return "hdl64e";
    case BeamLayout::vls128: return "vls128";
  }
  return "vlp16";
}

bool parse_beam_layout(const std::string& name, BeamLayout* layout) {
  for (const BeamLayout l :
       {BeamLayout::vlp16, BeamLayout::hdl32e, BeamLayout::hdl64e, BeamLayout::vls128}) {
    if (name == to_string(l)) {
      *layout = l;
      return true;
    }
  }
  return false;
}

double SensorVariant::reported_intensity(double intensity) const {
  const double v = std::max(0.0, intensity) / 255.0;
  const double curved = intensity_gamma == 1.0 ? v : std::pow(v, intensity_gamma);
  const double value = std::min(intensity_clamp_max, 255.0 * intensity_gain * curved);
  return rounding == IntensityRounding::floor ? std::floor(value) : value;
}

void SensorVariant::apply(Firing& firing) const {
  if (is_identity_calibration()) {
    return;
  }
  std::uint8_t kept = 0;
  const std::uint8_t n = std::min<std::uint8_t>(firing.count, kMaxEchoesPerFiring);
  for (std::uint8_t i = 0; i < n; ++i) {
    SimEcho e = firing.echoes[i];
    if (e.range_m < min_range_m) {
      continue;
    }
    e.intensity = reported_intensity(e.intensity);
    firing.echoes[kept++] = e;
  }
  for (std::uint8_t i = kept; i < n; ++i) {
    firing.echoes[i] = SimEcho{};
  }
  firing.count = kept;
}

}  // namespace lidarwx::sim
