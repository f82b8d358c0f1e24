// A spinning VLP-16 in a generated scene: firing groups in the order and timing of the real
// sensor (block of two 16-laser sequences every 110.592 us), each firing ray-cast into the
// scene at its own time, echoes kept by the clear-air detection model (docs/scenes.md).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include "lidarwx/sensor_model.hpp"
#include "lidarwx/sim/firing.hpp"
#include "lidarwx/sim/scene.hpp"
#include "lidarwx/sim/sensor_optics.hpp"

namespace lidarwx::sim {

/// The VLP-16's spin rates: 300..1200 rpm (5..20 Hz).
inline bool valid_rpm(double rpm) { return rpm >= 300.0 && rpm <= 1200.0; }

struct SceneSourceConfig {
  /// The sensor frame's origin stands this high above the ground, at world (0, 0).
  double mount_height_m = 1.8;
  /// Mount rotation, sensor to world, applied as yaw * pitch * roll (REP-103 right-hand
  /// rotations about x, y, z: positive pitch tilts the front down).
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double yaw_deg = 0.0;
  /// make_scene_source only: added to the scenario's own mount height.
  double mount_height_offset_m = 0.0;
  double rpm = 600.0;  ///< 300..1200 on the real sensor; 600 = 10 Hz
  /// Azimuth of the first group. The default lies 1 degree before the pipeline's default
  /// frame cut (18000), so the stream holds only a sliver before the first cut.
  std::uint16_t start_azimuth_cdeg = 17900;
  /// Rotation after the requested revolutions: carries the stream past the last cut by
  /// 10 degrees, more than one single-return packet at 1200 rpm (the packet writer drops a
  /// partial last packet).
  std::uint32_t extra_cdeg = 1100;
  double start_time_s = 1700000000.0;          ///< host clock of the first firing
  std::uint32_t start_timestamp_us = 800000000;  ///< its top-of-hour stamp (same instant)
  double scene_start_s = 0.0;                  ///< scene time of the first firing
  /// Keep only echoes the sensor detects in clear air (SensorOptics::detected). false:
  /// keep every echo within (overlap_start_m, max_range_m], e.g. for a weather model that
  /// applies the threshold itself.
  bool detect = true;
  SensorOptics optics{};
};

/// False with a one-line *error when the configuration is unusable.
bool validate(const SceneSourceConfig& config, std::string* error);
/// Row-major sensor-to-world rotation of the mount (yaw * pitch * roll).
std::array<double, 9> mount_rotation(const SceneSourceConfig& config);

class SceneSource {
 public:
  /// Produces frames * 36000 + config.extra_cdeg centi-degrees of rotation. Throws
  /// std::invalid_argument when validate(config) fails.
  SceneSource(Scene scene, const SceneSourceConfig& config, std::uint32_t frames,
              std::uint64_t seed);

  /// The next azimuth group; false when all groups are out. Firing k of group g draws its
  /// random numbers from Rng(seed ^ salt, 32 g + k) only, so every firing is reproducible
  /// on its own. Time: 32 ray casts.
  bool next(FiringGroup& out);

  std::uint64_t total_groups() const { return total_groups_; }
  std::uint64_t groups_done() const { return group_; }
  const Scene& scene() const { return scene_; }
  const SceneSourceConfig& config() const { return config_; }

  /// World-frame ray of a firing: laser origin (with its vertical offset, as the decoder
  /// applies it) and unit direction, for an azimuth in degrees (Velodyne, clockwise).
  void ray(std::uint32_t laser, double azimuth_deg, Vec3* origin, Vec3* dir) const;

 private:
  /// Scene time of group g's first firing.
  double group_time(std::uint64_t g) const;
  std::uint16_t azimuth_cdeg(std::uint64_t g) const;
  /// ray() from cos and sin of the azimuth.
  void ray(std::uint32_t laser, double cos_az, double sin_az, Vec3* origin, Vec3* dir) const;

  Scene scene_;
  SceneSourceConfig config_;
  std::uint64_t seed_;
  std::uint64_t total_groups_ = 0;
  std::uint64_t group_ = 0;
  double cdeg_per_group_ = 0.0;
  double index_end_s_ = -std::numeric_limits<double>::infinity();  ///< of the scene's index
  std::array<double, 9> rotation_{};  ///< row-major sensor-to-world
  std::array<Vec3, vlp16::kLasers> origin_{};
  std::array<double, vlp16::kLasers> cos_el_{};
  std::array<double, vlp16::kLasers> sin_el_{};
  const double* cos_sin_cdeg_ = nullptr;  ///< cos, sin of every centi-degree, interleaved
};

/// The source `lidarwx simulate --scene NAME --frames N --seed S` runs: Scene::generate
/// (type, seed) seen with the default configuration. nullptr for an unknown name.
std::unique_ptr<SceneSource> make_scene_source(const std::string& name, std::uint32_t frames,
                                               std::uint64_t seed,
                                               const SceneSourceConfig& config = {});

}  // namespace lidarwx::sim
