// A generated scene seen by another Velodyne (HDL-32E, HDL-64E, VLS-128: their published
// elevation tables) and resampled onto the VLP-16's beams and timing with the resampler of
// `lidarwx convert` (cloud_resampler.hpp), as a user does with such a sensor's data.
// Weather is applied to the source sensor's own firings, before resampling: the fog and
// rain are seen by that sensor. docs/simulation.md, "Sensor randomisation".
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <vector>

#include "lidarwx/sim/cloud_resampler.hpp"
#include "lidarwx/sim/scene_source.hpp"
#include "lidarwx/sim/sensor_variant.hpp"
#include "lidarwx/sim/weather.hpp"

namespace lidarwx::sim {

/// Beam elevations (deg) of a layout, and its azimuth columns per revolution at 600 rpm.
std::vector<double> beam_elevations_deg(BeamLayout layout);
std::uint32_t columns_per_revolution(BeamLayout layout, double rpm);

class ResampledSceneSource {
 public:
  /// config: mount, rpm, clear-air optics (as SceneSource). weather: applied to every
  /// source firing with Rng(weather_seed, firing id). Throws std::invalid_argument for a
  /// configuration SceneSource or CloudResampler refuses.
  ResampledSceneSource(Scene scene, BeamLayout layout, const SceneSourceConfig& config,
                       std::uint32_t frames, std::uint64_t seed, const WeatherModel& weather,
                       std::uint64_t weather_seed);
  /// The next VLP-16 firing group; false when all are out.
  bool next(FiringGroup& out);

 private:
  void cast_revolution(std::uint32_t rev, std::vector<CloudPoint>* points);

  Scene scene_;
  SceneSourceConfig config_;
  std::vector<double> elevations_deg_;
  std::uint32_t columns_ = 0;
  std::uint32_t frames_ = 0;
  std::uint32_t rev_ = 0;
  bool finished_ = false;
  std::uint64_t seed_;
  WeatherModel weather_;
  std::uint64_t weather_seed_;
  std::array<double, 9> rotation_{};
  double index_end_s_ = -1.0;
  std::deque<FiringGroup> queue_;
  std::unique_ptr<CloudResampler> resampler_;
};

}  // namespace lidarwx::sim
