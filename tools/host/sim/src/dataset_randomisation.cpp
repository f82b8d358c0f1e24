#include "lidarwx/sim/dataset_randomisation.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <cstdio>

#include "lidarwx/sim/rng.hpp"

namespace lidarwx::sim {
namespace {

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (const char c : text) {
    h = (h ^ static_cast<unsigned char>(c)) * 0x100000001B3ULL;
  }
  return h;
}

/// A numeric field, the smallest and largest value it may take.
template <class Variant>
struct Field {
  const char* key;
  double Variant::*member;
  double min;
  double max;
};

const Field<PhysicsVariant> kPhysicsFields[] = {
    {"threshold_scale", &PhysicsVariant::threshold_scale, 1e-3, 1e3},
    {"near_field_m", &PhysicsVariant::near_field_m, 0.0, 1e3},
    {"noise_sigma", &PhysicsVariant::noise_sigma, 0.0, 5.0},
    {"overlap_start_m", &PhysicsVariant::overlap_start_m, 0.0, 20.0},
    {"overlap_full_m", &PhysicsVariant::overlap_full_m, 0.0, 50.0},
    {"fog_backscatter_times_mor", &PhysicsVariant::fog_backscatter_times_mor, 0.0, 10.0},
    {"extinction_factor", &PhysicsVariant::extinction_factor, 1e-3, 10.0},
    {"forward_scatter_reduction", &PhysicsVariant::forward_scatter_reduction, 0.0, 0.99},
    {"marshall_palmer_n0_factor", &PhysicsVariant::marshall_palmer_n0_factor, 1e-3, 1e3},
    {"marshall_palmer_lambda_factor", &PhysicsVariant::marshall_palmer_lambda_factor, 1e-2, 1e2},
    {"drop_reflectivity", &PhysicsVariant::drop_reflectivity, 0.0, 1.0},
    {"wet_ground_max_loss", &PhysicsVariant::wet_ground_max_loss, 0.0, 1.0},
    {"beam_divergence_factor", &PhysicsVariant::beam_divergence_factor, 1e-2, 1e2},
};

const Field<SensorVariant> kSensorFields[] = {
    {"intensity_gain", &SensorVariant::intensity_gain, 1e-3, 1e3},
    {"intensity_gamma", &SensorVariant::intensity_gamma, 0.05, 20.0},
    {"intensity_clamp_max", &SensorVariant::intensity_clamp_max, 1.0, 255.0},
    {"min_range_m", &SensorVariant::min_range_m, 0.0, 20.0},
    {"mount_height_offset_m", &SensorVariant::mount_height_offset_m, -1.0, 3.0},
    {"pitch_deg", &SensorVariant::pitch_deg, -10.0, 10.0},
};

const char* const kRoundingKey = "rounding";

template <class Variant, std::size_t N>
const Field<Variant>* find_field(const Field<Variant> (&fields)[N], const std::string& key) {
  for (const Field<Variant>& f : fields) {
    if (key == f.key) return &f;
  }
  return nullptr;
}

template <class Variant, std::size_t N>
std::string keys_of(const Field<Variant> (&fields)[N]) {
  std::string s;
  for (const Field<Variant>& f : fields) {
    s += (s.empty() ? "" : ", ") + std::string(f.key);
  }
  return s;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

/// One table's entries. `lookup(key, &min, &max)` says whether a numeric key exists;
/// `choice_ok(key, value)` whether a named choice is allowed.
template <class Lookup, class ChoiceOk>
bool parse_table(const toml::table& table, const std::string& path, const std::string& section,
                 const std::string& known, Lookup lookup, ChoiceOk choice_ok,
                 std::vector<ParameterRange>* out, std::string* error) {
  for (const auto& [k, node] : table) {
    const std::string key(k.str());
    const std::string name = section + "." + key;
    auto fail = [&](const std::string& why) {
      *error = path + ": " + name + ": " + why;
      return false;
    };
    ParameterRange range;
    range.key = key;
    double min = 0.0;
    double max = 0.0;
    const bool numeric = lookup(key, &min, &max);
    if (!numeric && !choice_ok(key, nullptr)) {
      return fail("unknown key (known: " + known + ")");
    }
    const toml::array* values = node.as_array();
    if (const toml::table* t = node.as_table()) {
      values = (*t)["log_uniform"].as_array();
      if (values == nullptr || t->size() != 1) {
        return fail("a table must be { log_uniform = [lo, hi] }");
      }
      range.log_uniform = true;
    }
    if (!numeric) {
      if (values == nullptr || values->empty()) return fail("must be a list of choices");
      for (const auto& v : *values) {
        const std::string c = v.value_or(std::string{});
        if (!choice_ok(key, &c)) return fail("unknown choice '" + c + "'");
        range.choices.push_back(c);
      }
      out->push_back(range);
      continue;
    }
    if (values != nullptr) {
      if (values->size() != 2 || !(*values)[0].is_number() || !(*values)[1].is_number()) {
        return fail("a range must be [lo, hi], two numbers");
      }
      range.lo = (*values)[0].value_or(0.0);
      range.hi = (*values)[1].value_or(0.0);
    } else if (node.is_number()) {
      range.lo = range.hi = node.value_or(0.0);
    } else {
      return fail("must be a number, [lo, hi] or { log_uniform = [lo, hi] }");
    }
    if (!std::isfinite(range.lo) || !std::isfinite(range.hi)) return fail("must be finite");
    if (range.lo > range.hi) {
      return fail("lo " + number(range.lo) + " > hi " + number(range.hi));
    }
    if (range.log_uniform && !(range.lo > 0.0)) return fail("a log_uniform range must be above 0");
    if (range.lo < min || range.hi > max) {
      return fail("must lie within " + number(min) + ".." + number(max));
    }
    out->push_back(range);
  }
  return true;
}

double draw(const ParameterRange& r, std::uint64_t seed, const std::string& source,
            const std::string& section) {
  Rng rng(seed ^ fnv1a("variant/" + source), fnv1a(section + "." + r.key));
  const double u = rng.uniform();
  if (r.lo == r.hi) return r.lo;
  if (r.log_uniform) return std::exp(std::log(r.lo) + u * (std::log(r.hi) - std::log(r.lo)));
  return r.lo + u * (r.hi - r.lo);
}

std::size_t draw_choice(const ParameterRange& r, std::uint64_t seed, const std::string& source,
                        const std::string& section) {
  Rng rng(seed ^ fnv1a("variant/" + source), fnv1a(section + "." + r.key));
  const auto n = static_cast<double>(r.choices.size());
  return std::min(r.choices.size() - 1, static_cast<std::size_t>(rng.uniform() * n));
}

}  // namespace

std::string physics_keys() { return keys_of(kPhysicsFields); }
std::string sensor_keys() { return keys_of(kSensorFields) + ", " + kRoundingKey; }

bool parse_randomisation(const toml::table& spec, const std::string& path, Randomisation* out,
                         std::string* error) {
  Randomisation r;
  if (const toml::node_view<const toml::node> p = spec["physics"]; p) {
    const toml::table* t = p.as_table();
    if (t == nullptr) {
      *error = path + ": physics: must be a table";
      return false;
    }
    auto lookup = [](const std::string& key, double* min, double* max) {
      const auto* f = find_field(kPhysicsFields, key);
      if (f != nullptr) {
        *min = f->min;
        *max = f->max;
      }
      return f != nullptr;
    };
    auto no_choice = [](const std::string&, const std::string*) { return false; };
    if (!parse_table(*t, path, "physics", physics_keys(), lookup, no_choice, &r.physics, error)) {
      return false;
    }
  }
  if (const toml::node_view<const toml::node> s = spec["sensor"]; s) {
    const toml::table* t = s.as_table();
    if (t == nullptr) {
      *error = path + ": sensor: must be a table";
      return false;
    }
    auto lookup = [](const std::string& key, double* min, double* max) {
      const auto* f = find_field(kSensorFields, key);
      if (f != nullptr) {
        *min = f->min;
        *max = f->max;
      }
      return f != nullptr;
    };
    auto rounding = [](const std::string& key, const std::string* value) {
      return key == kRoundingKey &&
             (value == nullptr || *value == "nearest" || *value == "floor");
    };
    if (!parse_table(*t, path, "sensor", sensor_keys(), lookup, rounding, &r.sensor, error)) {
      return false;
    }
  }
  *out = r;
  return true;
}

PhysicsVariant sample_physics(const Randomisation& r, std::uint64_t seed, const std::string& source) {
  PhysicsVariant v;
  for (const ParameterRange& range : r.physics) {
    v.*(find_field(kPhysicsFields, range.key)->member) = draw(range, seed, source, "physics");
  }
  // The overlap cannot be full before it starts.
  v.overlap_full_m = std::max(v.overlap_full_m, v.overlap_start_m);
  return v;
}

SensorVariant sample_sensor(const Randomisation& r, std::uint64_t seed, const std::string& source) {
  SensorVariant v;
  for (const ParameterRange& range : r.sensor) {
    if (range.key == kRoundingKey) {
      const std::string& c = range.choices[draw_choice(range, seed, source, "sensor")];
      v.rounding = c == "floor" ? IntensityRounding::floor : IntensityRounding::nearest;
      continue;
    }
    v.*(find_field(kSensorFields, range.key)->member) = draw(range, seed, source, "sensor");
  }
  return v;
}

std::string variant_csv_header() {
  std::string h = "layout";
  for (const auto& f : kPhysicsFields) h += std::string(",") + f.key;
  for (const auto& f : kSensorFields) h += std::string(",") + f.key;
  return h + "," + kRoundingKey;
}

std::string variant_csv_row(const PhysicsVariant& p, const SensorVariant& s) {
  std::string row = to_string(s.layout);
  char buf[40];
  for (const auto& f : kPhysicsFields) {
    std::snprintf(buf, sizeof buf, ",%.9g", p.*(f.member));
    row += buf;
  }
  for (const auto& f : kSensorFields) {
    std::snprintf(buf, sizeof buf, ",%.9g", s.*(f.member));
    row += buf;
  }
  return row + (s.rounding == IntensityRounding::floor ? ",floor" : ",nearest");
}

}  // namespace lidarwx::sim
