// A labelled dataset from one spec file (TOML): sources (recordings and generated scenes),
// each assigned to the train or test split as a whole (never by frame, as the paper split
// by setup), times a grid of conditions, in one or more return modes.
//
// Output DIR/<mode>/<source>/<condition>.pcap with its .labels.csv, and DIR/<mode>/frames.csv
// with one row per frame: source, split, condition, MOR, rain rate, frame bookkeeping and
// every feature. Same spec, same bytes.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "lidarwx/sim/dataset_randomisation.hpp"
#include "lidarwx/sim/weather.hpp"
#include "lidarwx/vlp16_packet.hpp"

namespace lidarwx::sim {

struct DatasetSource {
  std::string name;
  std::string recording;  ///< absolute path, or empty for a scene
  std::string scene;
  std::uint32_t frames = 0;
  double rpm = 600.0;     ///< scenes only: 300..1200 (5..20 Hz)
  std::string split;      ///< "train" or "test"
  /// Scenes only: the sensor whose beams ray-cast the scene before resampling to VLP-16.
  BeamLayout layout = BeamLayout::vlp16;
  /// Sensor group for leave-one-sensor-out scores (frames.csv column `sensor`): by default
  /// "vlp16", or "<layout>_resampled" for another layout.
  std::string sensor;
};

struct DatasetSpec {
  std::string name;
  std::uint64_t seed = 0;
  std::vector<vlp16::ReturnMode> modes;
  std::vector<WeatherCondition> conditions;
  std::vector<DatasetSource> sources;
  /// [physics] and [sensor]: empty = every source in the default variants.
  Randomisation randomisation;
};

/// Parses a spec; relative recording paths are resolved against the spec's folder.
/// False with a one-line *error naming the file and the key.
bool load_dataset_spec(const std::string& path, DatasetSpec* spec, std::string* error);
/// The same for spec text in memory, as if read from `path` (errors, relative paths).
bool parse_dataset_spec(std::string_view text, const std::string& path, DatasetSpec* spec,
                        std::string* error);

/// "clear", "fog_mor30", "rain_15mmh": the file-name form of a condition.
std::string condition_tag(const WeatherCondition& c);

/// The variants a source of this spec is simulated in.
PhysicsVariant source_physics(const DatasetSpec& spec, const DatasetSource& source);
SensorVariant source_sensor(const DatasetSpec& spec, const DatasetSource& source);

/// Builds everything under out_dir (and out_dir/sources.csv: each source's variants). progress(done, total) after each simulation.
bool build_dataset(const DatasetSpec& spec, const std::string& out_dir, std::string* error,
                   const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace lidarwx::sim
