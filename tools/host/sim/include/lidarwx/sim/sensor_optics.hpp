// What the VLP-16's receiver can detect: one threshold model shared by the scene ray
// caster (clear air) and the weather model (attenuated echoes, fog and rain returns).
//
// An echo of reported intensity I (calibrated reflectivity byte, after attenuation) at
// range R is detected when I >= k_far * (R^2 + near_field_m^2) * exp(noise_sigma * z),
// z ~ N(0, 1) per echo. The R^2 term is the 1/R^2 law with k_far set by the datasheet
// (a 10 % target at 100 m is just detected); the near-field term is the receiver's reduced
// sensitivity at short range, without which every beam would report fog at any MOR
// (its value is calibrated in docs/simulation.md). Nothing closer than the start of the
// transmitter-receiver overlap is ever detected.
#pragma once

#include "lidarwx/sim/rng.hpp"

namespace lidarwx::sim {

struct SensorOptics {
  double k_far = 10.0 / (100.0 * 100.0);  ///< intensity per m^2: 10 % (byte 10) at 100 m
  double near_field_m = 29.0;
  double noise_sigma = 0.42;              ///< lognormal threshold noise (speckle, shot noise)
  double overlap_start_m = 0.9;           ///< no overlap (no signal) below this range
  double overlap_full_m = 1.0;            ///< full overlap from here on
  double max_range_m = 131.0;             ///< 65535 * 2 mm

  /// Overlap function xi(R): 0 below overlap_start_m, 1 above overlap_full_m, linear between.
  /// In the header: the detection tests call it per echo.
  double overlap(double range_m) const {
    if (range_m <= overlap_start_m) {
      return 0.0;
    }
    if (range_m >= overlap_full_m) {
      return 1.0;
    }
    return (range_m - overlap_start_m) / (overlap_full_m - overlap_start_m);
  }
  /// Noise-free threshold intensity at this range.
  double threshold(double range_m) const {
    return k_far * (range_m * range_m + near_field_m * near_field_m);
  }
  /// One detection decision with threshold noise drawn from rng.
  bool detected(double intensity, double range_m, Rng& rng) const;
};

}  // namespace lidarwx::sim
