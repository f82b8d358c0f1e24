// Physics-based fog and rain on lidar firings. Formulas, parameters and sources:
// docs/simulation.md. The model is separate from where firings come from (recordings or
// ray-cast scenes): it applies the same way to both.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "lidarwx/sim/firing.hpp"
#include "lidarwx/sim/physics_variant.hpp"
#include "lidarwx/sim/rng.hpp"
#include "lidarwx/sim/sensor_optics.hpp"

namespace lidarwx::sim {

struct WeatherCondition {
  enum class Kind : std::uint8_t { clear = 0, rain, fog };
  Kind kind = Kind::clear;
  double mor_m = 0.0;      ///< fog: meteorological optical range (WMO, 5 % contrast), > 0
  double rain_mm_h = 0.0;  ///< rain: rate, >= 0

  static WeatherCondition clear() { return {}; }
  static WeatherCondition fog(double mor_m) { return {Kind::fog, mor_m, 0.0}; }
  static WeatherCondition rain(double rate_mm_h) { return {Kind::rain, 0.0, rate_mm_h}; }
};

/// "clear", "rain" or "fog".
const char* to_string(WeatherCondition::Kind kind);

class WeatherModel {
 public:
  /// Builds the model's tables (fog return, rain-drop statistics) once: 0.6 to 6 ms for fog
  /// or rain, nothing for clear weather.
  /// Throws std::invalid_argument for a fog MOR that is not a positive finite number or a
  /// rain rate that is negative or not finite.
  explicit WeatherModel(const WeatherCondition& condition);
  /// The same with a receiver other than the default SensorOptics.
  WeatherModel(const WeatherCondition& condition, const SensorOptics& optics);
  /// The same in one physics variant (its receiver: physics.optics()).
  WeatherModel(const WeatherCondition& condition, const PhysicsVariant& physics);
  /// A receiver and a physics variant given separately (the variant's weather fields only).
  WeatherModel(const WeatherCondition& condition, const SensorOptics& optics,
               const PhysicsVariant& physics);

  /// Changes one firing in place: attenuates every echo's intensity along its two-way
  /// path, removes echoes that fall below the detection threshold, and adds fog
  /// backscatter or rain-drop echoes. Clear weather leaves the firing unchanged.
  /// Deterministic for a given rng state.
  ///
  /// The echoes already in the firing are taken as detected in clear air by the same
  /// SensorOptics: an echo is kept with the probability of being detected at its new
  /// intensity *given* that it was detected at its old one, so clear-air detection followed
  /// by apply() detects an echo exactly as often as SensorOptics::detected() would at the
  /// attenuated intensity. Hard echoes are kept first; weather echoes are added nearest
  /// first while the firing has room (kMaxEchoesPerFiring).
  /// Cost: O(echoes in the firing); no allocation.
  void apply(Firing& firing, Rng& rng) const;

  /// Extinction coefficient at 905 nm, 1/m.
  double extinction_per_m() const { return alpha_; }
  const WeatherCondition& condition() const { return condition_; }
  const SensorOptics& optics() const;

  /// Fog: probability that a firing with no hard target within reach gets a fog echo.
  /// 0 for other conditions.
  double fog_echo_probability() const;
  /// Fog: apparent intensity (reflectivity-byte scale, after attenuation) of the fog return
  /// reported at this range; 0 outside the table or for other conditions.
  double fog_echo_intensity(double range_m) const;
  /// Rain: expected number of detected drop echoes per firing with an unobstructed beam.
  /// 0 for other conditions.
  double rain_echo_rate() const;
  /// Rain: intensity factor of an echo flagged `ground` (wet road); 1 for other conditions.
  double wet_ground_factor() const;

 private:
  struct Tables;
  void apply_fog(Firing& firing, Rng& rng) const;
  void apply_rain(Firing& firing, Rng& rng) const;

  WeatherCondition condition_;
  double alpha_ = 0.0;
  // Shared, immutable: copies of a model are cheap and use the same tables.
  std::shared_ptr<const Tables> tables_;
};

}  // namespace lidarwx::sim
