// One simulation run: a firing source (recording or scene), the weather model, the packet
// writer and a pcap, plus a per-frame label file beside it (FILE.labels.csv).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "lidarwx/linux/capture_reader.hpp"
#include "lidarwx/sensor_pipeline.hpp"
#include "lidarwx/sim/firing.hpp"
#include "lidarwx/sim/physics_variant.hpp"
#include "lidarwx/sim/sensor_variant.hpp"
#include "lidarwx/sim/weather.hpp"
#include "lidarwx/vlp16_packet.hpp"

namespace lidarwx::sim {

struct SimulationSpec {
  std::string input_path;        ///< a recording, or empty for a generated scene
  std::string scene;             ///< scenario type when input_path is empty
  std::uint32_t frames = 0;      ///< scene revolutions to generate
  double rpm = 600.0;            ///< scene spin rate, 300..1200 (a recording keeps its own)
  WeatherCondition condition{};
  /// The weather physics and the receiver (also the scene's clear-air detection).
  PhysicsVariant physics{};
  /// Intensity calibration, minimum range, mount and beam layout (the layout and mount
  /// for scenes only). The defaults change nothing.
  SensorVariant sensor{};
  vlp16::ReturnMode output_mode = vlp16::ReturnMode::dual;
  std::uint64_t seed = 1;        ///< weather draws (and the scene, unless scene_seed is set)
  /// Scene generation seed; 0 = use `seed`. A dataset keeps one scene across conditions.
  std::uint64_t scene_seed = 0;
  std::string output_path;       ///< .pcap; labels go to output_path + ".labels.csv"
  host::CaptureOptions capture{};
  /// Compute the features of every output frame (SimulationResult::frame_results); without
  /// them the labels pass only cuts frames, which is much cheaper in fog.
  bool compute_features = true;
};

struct SimulationResult {
  std::uint64_t groups = 0;
  std::uint64_t packets = 0;
  std::uint32_t frames = 0;           ///< frames the library cuts from the output
  std::uint32_t complete_frames = 0;
  double simulated_seconds = 0.0;     ///< sensor time covered by the output
  /// Every frame of the output as the library decodes it (default pipeline configuration):
  /// the same frames as the label file, with their features.
  std::vector<FrameResult> frame_results;
};

/// Checks the spec's values: a one-line *error for an unknown scene, MOR <= 0, a
/// negative rain rate, frames = 0 for a scene, or no output path.
bool validate(const SimulationSpec& spec, std::string* error);

/// Runs the simulation. Nothing is left at the output paths on failure.
/// progress(fraction) is called now and then when given.
bool simulate(const SimulationSpec& spec, SimulationResult* result, std::string* error,
              const std::function<void(double)>& progress = {});

/// Path of the label file of an output pcap.
std::string labels_path(const std::string& output_path);

}  // namespace lidarwx::sim
