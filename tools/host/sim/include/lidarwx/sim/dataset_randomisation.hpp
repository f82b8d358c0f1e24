// The [physics] and [sensor] tables of a dataset spec: a range per uncertain parameter,
// and the per-source draw of one PhysicsVariant and one SensorVariant from them.
//
// A value is fixed (`near_field_m = 29`), uniform (`near_field_m = [15, 45]`), log-uniform
// (`intensity_gain = { log_uniform = [0.05, 2.0] }`) or, for a named choice, one of a list
// (`rounding = ["nearest", "floor"]`). Each source draws each parameter from its own
// random stream, Rng(seed ^ hash("variant/" + source), hash(section.key)): the draw depends
// on the seed, the source name and the key only, so a whole variant belongs to one source
// and leave-one-source-out cross-validation holds it out.
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <string>
#include <vector>

#include "lidarwx/sim/physics_variant.hpp"
#include "lidarwx/sim/sensor_variant.hpp"

namespace lidarwx::sim {

struct ParameterRange {
  std::string key;  ///< field name, e.g. "near_field_m"
  double lo = 0.0;
  double hi = 0.0;
  bool log_uniform = false;
  std::vector<std::string> choices;  ///< named choice: one drawn uniformly
};

struct Randomisation {
  std::vector<ParameterRange> physics;
  std::vector<ParameterRange> sensor;
  bool empty() const { return physics.empty() && sensor.empty(); }
};

/// Reads spec["physics"] and spec["sensor"] (both optional). False with a one-line *error
/// "PATH: physics.KEY: reason" for an unknown key, lo > hi, a log range not above 0, or a
/// value outside what the parameter can take.
bool parse_randomisation(const toml::table& spec, const std::string& path, Randomisation* out,
                         std::string* error);

/// The field names each table accepts, comma-separated (for errors and docs).
std::string physics_keys();
std::string sensor_keys();

/// One source's variants. An empty Randomisation gives the defaults.
PhysicsVariant sample_physics(const Randomisation& r, std::uint64_t seed, const std::string& source);
SensorVariant sample_sensor(const Randomisation& r, std::uint64_t seed, const std::string& source);

/// CSV header and row of a source's variants (sources.csv of a dataset).
std::string variant_csv_header();
std::string variant_csv_row(const PhysicsVariant& p, const SensorVariant& s);

}  // namespace lidarwx::sim
