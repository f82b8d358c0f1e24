#include "lidarwx/sim/dataset.hpp"

#include <toml++/toml.h>

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "lidarwx/sim/scene_source.hpp"
#include "lidarwx/sim/simulation.hpp"
#include "toml_guard.hpp"

namespace lidarwx::sim {
namespace {

namespace fs = std::filesystem;

// FNV-1a: a stable hash for deriving per-run seeds from names.
std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (const char c : text) {
    h = (h ^ static_cast<unsigned char>(c)) * 0x100000001B3ULL;
  }
  return h;
}

std::string number_tag(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

std::string condition_tag(const WeatherCondition& c) {
  switch (c.kind) {
    case WeatherCondition::Kind::clear: return "clear";
    case WeatherCondition::Kind::fog: return "fog_mor" + number_tag(c.mor_m);
    case WeatherCondition::Kind::rain: return "rain_" + number_tag(c.rain_mm_h) + "mmh";
  }
  return "clear";
}

namespace {

bool spec_from_table(const toml::table& t, const std::string& path, DatasetSpec* spec,
                     std::string* error);

}  // namespace

bool load_dataset_spec(const std::string& path, DatasetSpec* spec, std::string* error) {
  std::string text;
  return toml_guard::read_text_file(path, &text, error) &&
         parse_dataset_spec(text, path, spec, error);
}

bool parse_dataset_spec(std::string_view text, const std::string& path, DatasetSpec* spec,
                        std::string* error) {
  if (const std::string why = toml_guard::unsafe_character_message(text); !why.empty()) {
    *error = path + ": " + why;
    return false;
  }
  toml::table t;
  try {
    t = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    *error = path + ": " + std::string(e.description());
    return false;
  }
  return spec_from_table(t, path, spec, error);
}

namespace {

bool spec_from_table(const toml::table& t, const std::string& path, DatasetSpec* spec,
                     std::string* error) {
  auto fail = [&](const std::string& key, const std::string& why) {
    *error = path + ": " + key + ": " + why;
    return false;
  };
  DatasetSpec s;
  s.name = t["name"].value_or(std::string{});
  if (s.name.empty()) return fail("name", "missing");
  const auto seed = t["seed"].value<std::int64_t>();
  if (!seed || *seed < 0) return fail("seed", "missing or negative");
  s.seed = static_cast<std::uint64_t>(*seed);
  const toml::array* modes = t["return_modes"].as_array();
  if (modes == nullptr || modes->empty()) return fail("return_modes", "missing");
  for (const auto& m : *modes) {
    const std::string v = m.value_or(std::string{});
    if (v == "dual") s.modes.push_back(vlp16::ReturnMode::dual);
    else if (v == "strongest") s.modes.push_back(vlp16::ReturnMode::strongest);
    else if (v == "last") s.modes.push_back(vlp16::ReturnMode::last);
    else return fail("return_modes", "unknown mode '" + v + "'");
  }
  const toml::table* conditions = t["conditions"].as_table();
  if (conditions == nullptr) return fail("conditions", "missing");
  if ((*conditions)["clear"].value_or(false)) s.conditions.push_back(WeatherCondition::clear());
  if (const toml::array* fog = (*conditions)["fog_mor_m"].as_array()) {
    for (const auto& v : *fog) {
      const double mor = v.value_or(-1.0);
      if (!(mor > 0.0)) return fail("conditions.fog_mor_m", "every MOR must be > 0");
      s.conditions.push_back(WeatherCondition::fog(mor));
    }
  }
  if (const toml::array* rain = (*conditions)["rain_mm_h"].as_array()) {
    for (const auto& v : *rain) {
      const double rate = v.value_or(-1.0);
      if (!(rate >= 0.0)) return fail("conditions.rain_mm_h", "every rate must be >= 0");
      s.conditions.push_back(WeatherCondition::rain(rate));
    }
  }
  if (s.conditions.empty()) return fail("conditions", "no condition");
  if (!parse_randomisation(t, path, &s.randomisation, error)) return false;
  for (const auto& [k, node] : t) {
    static const char* const kKnown[] = {"name", "seed", "return_modes", "conditions",
                                         "sources", "physics", "sensor"};
    bool known = false;
    for (const char* key : kKnown) known = known || k.str() == key;
    if (!known) return fail(std::string(k.str()), "unknown key");
  }
  const toml::array* sources = t["sources"].as_array();
  if (sources == nullptr || sources->empty()) return fail("sources", "missing");
  const fs::path base = fs::path(path).parent_path();
  for (std::size_t i = 0; i < sources->size(); ++i) {
    const toml::table* src = (*sources)[i].as_table();
    const std::string key = "sources[" + std::to_string(i) + "]";
    if (src == nullptr) return fail(key, "not a table");
    DatasetSource d;
    d.name = (*src)["name"].value_or(std::string{});
    d.split = (*src)["split"].value_or(std::string{});
    d.recording = (*src)["recording"].value_or(std::string{});
    d.scene = (*src)["scene"].value_or(std::string{});
    const std::int64_t frames = (*src)["frames"].value_or(std::int64_t{0});
    if (frames < 0 || frames > std::int64_t{UINT32_MAX}) {
      return fail(key + ".frames", "must be within 0..4294967295");
    }
    d.frames = static_cast<std::uint32_t>(frames);
    if (d.name.empty()) return fail(key + ".name", "missing");
    if (d.split != "train" && d.split != "test") return fail(key + ".split", "must be train or test");
    if (d.recording.empty() == d.scene.empty()) {
      return fail(key, "needs exactly one of recording or scene");
    }
    if (!d.recording.empty() && fs::path(d.recording).is_relative()) {
      d.recording = (base / d.recording).lexically_normal().string();
    }
    if (!d.scene.empty() && d.frames == 0) return fail(key + ".frames", "must be >= 1");
    if (const auto rpm = (*src)["rpm"].value<double>(); rpm.has_value()) {
      if (d.scene.empty()) return fail(key + ".rpm", "only for a scene (a recording keeps its own)");
      if (!valid_rpm(*rpm)) return fail(key + ".rpm", "must be within 300..1200");
      d.rpm = *rpm;
    }
    if (const auto layout = (*src)["layout"].value<std::string>(); layout.has_value()) {
      if (d.scene.empty()) return fail(key + ".layout", "only for a scene");
      if (!parse_beam_layout(*layout, &d.layout)) {
        return fail(key + ".layout", "unknown layout '" + *layout + "' (vlp16, hdl32e, hdl64e, vls128)");
      }
    }
    d.sensor = (*src)["sensor"].value_or(
        d.layout == BeamLayout::vlp16 ? std::string("vlp16")
                                      : std::string(to_string(d.layout)) + "_resampled");
    for (const auto& [sk, node] : *src) {
      static const char* const kKnown[] = {"name",  "split", "recording", "scene",
                                           "frames", "rpm",  "layout",    "sensor"};
      bool known = false;
      for (const char* k : kKnown) known = known || sk.str() == k;
      if (!known) return fail(key + "." + std::string(sk.str()), "unknown key");
    }
    for (const DatasetSource& other : s.sources) {
      if (other.name == d.name) return fail(key + ".name", "duplicate '" + d.name + "'");
    }
    s.sources.push_back(d);
  }
  *spec = s;
  return true;
}

}  // namespace

PhysicsVariant source_physics(const DatasetSpec& spec, const DatasetSource& source) {
  return sample_physics(spec.randomisation, spec.seed, source.name);
}

SensorVariant source_sensor(const DatasetSpec& spec, const DatasetSource& source) {
  SensorVariant v = sample_sensor(spec.randomisation, spec.seed, source.name);
  v.layout = source.layout;
  if (!source.recording.empty()) {
    // A recording has its own mount: only the reported values can change.
    v.mount_height_offset_m = 0.0;
    v.pitch_deg = 0.0;
  }
  return v;
}

namespace {

bool write_sources_csv(const DatasetSpec& spec, const std::string& out_dir, std::string* error) {
  const std::string path = (fs::path(out_dir) / "sources.csv").string();
  std::ofstream out(path);
  out << "source,split,sensor," << variant_csv_header() << '\n';
  for (const DatasetSource& source : spec.sources) {
    out << source.name << ',' << source.split << ',' << source.sensor << ','
        << variant_csv_row(source_physics(spec, source), source_sensor(spec, source)) << '\n';
  }
  out.close();
  if (!out) {
    *error = path + ": cannot write";
    return false;
  }
  return true;
}

}  // namespace

bool build_dataset(const DatasetSpec& spec, const std::string& out_dir, std::string* error,
                   const std::function<void(std::size_t, std::size_t)>& progress) {
  const std::size_t total = spec.modes.size() * spec.sources.size() * spec.conditions.size();
  std::size_t done = 0;
  {
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec || !write_sources_csv(spec, out_dir, error)) {
      if (ec) *error = out_dir + ": " + ec.message();
      return false;
    }
  }
  for (const vlp16::ReturnMode mode : spec.modes) {
    const fs::path mode_dir = fs::path(out_dir) / vlp16::to_string(mode);
    std::error_code ec;
    fs::create_directories(mode_dir, ec);
    if (ec) {
      *error = mode_dir.string() + ": " + ec.message();
      return false;
    }
    const std::string table = (mode_dir / "frames.csv").string();
    std::ofstream csv(table + ".partial");
    if (!csv) {
      *error = table + ": cannot write";
      return false;
    }
    csv << "source,split,sensor,condition,mor_m,rain_mm_h,frame,complete,start_time";
    for (std::size_t f = 0; f < kFeatureCount; ++f) {
      csv << ',' << feature_name(static_cast<Feature>(f));
    }
    csv << ",valid_mask\n";
    for (const DatasetSource& source : spec.sources) {
      fs::create_directories(mode_dir / source.name, ec);
      for (const WeatherCondition& condition : spec.conditions) {
        SimulationSpec run;
        run.input_path = source.recording;
        run.scene = source.scene;
        run.frames = source.frames;
        run.rpm = source.rpm;
        run.condition = condition;
        run.physics = source_physics(spec, source);
        run.sensor = source_sensor(spec, source);
        run.output_mode = mode;
        // Independent of the mode, so both modes see the same weather.
        run.seed = spec.seed ^ fnv1a(source.name + "/" + condition_tag(condition));
        // One scene per source, whatever the weather: conditions differ only in weather.
        run.scene_seed = spec.seed ^ fnv1a(source.name);
        run.output_path = (mode_dir / source.name / (condition_tag(condition) + ".pcap")).string();
        SimulationResult result;
        if (!simulate(run, &result, error)) {
          return false;
        }
        for (const FrameResult& fr : result.frame_results) {
          char head[256];
          std::snprintf(head, sizeof head, "%s,%s,%s,%s,%g,%g,%u,%d,%.6f", source.name.c_str(),
                        source.split.c_str(), source.sensor.c_str(), to_string(condition.kind),
                        condition.kind == WeatherCondition::Kind::fog ? condition.mor_m : 0.0,
                        condition.kind == WeatherCondition::Kind::rain ? condition.rain_mm_h : 0.0,
                        fr.info.index, fr.info.complete ? 1 : 0,
                        static_cast<double>(fr.info.start_time_us) * 1e-6);
          csv << head;
          for (std::size_t f = 0; f < kFeatureCount; ++f) {
            char v[40];
            std::snprintf(v, sizeof v, ",%.17g", fr.features.value[f]);
            csv << v;
          }
          csv << ',' << fr.features.valid_mask << '\n';
        }
        ++done;
        if (progress) progress(done, total);
      }
    }
    csv.close();
    if (!csv) {
      *error = table + ": write failed";
      return false;
    }
    fs::rename(table + ".partial", table, ec);
    if (ec) {
      *error = table + ": " + ec.message();
      return false;
    }
  }
  return true;
}

}  // namespace lidarwx::sim
