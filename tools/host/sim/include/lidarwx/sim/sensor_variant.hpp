// One sensor variant: what differs between two lidars (or two firmware versions) that
// report the same scene. The defaults leave the VLP-16 stream unchanged; a dataset samples
// one variant per source from its spec's [sensor] table (docs/simulation.md, "Sensor
// randomisation").
#pragma once

#include <cstdint>
#include <string>

#include "lidarwx/sim/firing.hpp"

namespace lidarwx::sim {

/// Ray-cast geometries a generated scene can be seen with before resampling to VLP-16.
enum class BeamLayout : std::uint8_t { vlp16 = 0, hdl32e, hdl64e, vls128 };
const char* to_string(BeamLayout layout);
bool parse_beam_layout(const std::string& name, BeamLayout* layout);

/// How the firmware turns the calibrated value into the reported byte.
enum class IntensityRounding : std::uint8_t { nearest = 0, floor };

struct SensorVariant {
  /// Reported byte = round(clamp_max * min(1, gain * (I / 255)^gamma * 255 / clamp_max)):
  /// gain and gamma model another calibration curve, clamp_max a firmware that saturates
  /// lower (e.g. 100 for diffuse-only reports).
  double intensity_gain = 1.0;
  double intensity_gamma = 1.0;
  double intensity_clamp_max = 255.0;
  IntensityRounding rounding = IntensityRounding::nearest;
  /// Echoes nearer than this are not reported (receiver blanking); 0: no blanking beyond
  /// the optics' own overlap.
  double min_range_m = 0.0;
  /// Generated scenes only: added to the scenario's mount height, and the mount pitch.
  double mount_height_offset_m = 0.0;
  double pitch_deg = 0.0;
  BeamLayout layout = BeamLayout::vlp16;

  bool is_identity_calibration() const {
    return intensity_gain == 1.0 && intensity_gamma == 1.0 && intensity_clamp_max == 255.0 &&
           rounding == IntensityRounding::nearest && min_range_m <= 0.0;
  }
  /// The reported intensity for a calibrated one (same byte scale, before the writer's
  /// rounding to nearest: a floor rounding returns a whole number).
  double reported_intensity(double intensity) const;
  /// Applies the calibration and the minimum range to every echo of the firing.
  void apply(Firing& firing) const;
};

}  // namespace lidarwx::sim
