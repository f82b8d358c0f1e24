// One physics variant of the weather simulator: every parameter docs/simulation.md marks
// uncertain ([A], [C], [D]) as a field. The defaults are the values the simulator used
// before randomisation, so PhysicsVariant{} reproduces it exactly. A dataset samples one
// variant per source from the ranges of its spec's [physics] table (dataset_randomisation).
#pragma once

#include "lidarwx/sim/sensor_optics.hpp"

namespace lidarwx::sim {

struct PhysicsVariant {
  // Detection (SensorOptics).
  double threshold_scale = 1.0;  ///< factor on k_far (the sensor's link budget)
  double near_field_m = 29.0;
  double noise_sigma = 0.42;
  double overlap_start_m = 0.9;
  double overlap_full_m = 1.0;

  // Fog.
  double fog_backscatter_times_mor = 0.046;  ///< beta * MOR, 1/sr
  /// alpha(905 nm) = extinction_factor * ln 20 / MOR (1 = wavelength-independent).
  double extinction_factor = 1.0;
  /// Multiple forward scattering: beyond a one-way optical depth of
  /// kForwardScatterOnsetDepth, the optical depth grows by (1 - this) per unit of alpha R.
  double forward_scatter_reduction = 0.0;

  // Rain.
  double marshall_palmer_n0_factor = 1.0;      ///< factor on N0 = 8000 m^-3 mm^-1
  double marshall_palmer_lambda_factor = 1.0;  ///< factor on Lambda = 4.1 R^-0.21 mm^-1
  double drop_reflectivity = 0.33;
  double wet_ground_max_loss = 0.5;  ///< intensity loss of a wet road at >= 20 mm/h
  double beam_divergence_factor = 1.0;  ///< factor on the 3.0 x 1.5 mrad divergence

  /// The receiver these detection parameters describe.
  SensorOptics optics() const {
    SensorOptics o;
    o.k_far *= threshold_scale;
    o.near_field_m = near_field_m;
    o.noise_sigma = noise_sigma;
    o.overlap_start_m = overlap_start_m;
    o.overlap_full_m = overlap_full_m;
    return o;
  }
};

/// Optical depth (one-way) from which multiple forward scattering lowers the effective
/// extinction (docs/simulation.md, "Extinction and hard targets").
inline constexpr double kForwardScatterOnsetDepth = 2.0;

}  // namespace lidarwx::sim
