#include "lidarwx/sim/scene_source.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "lidarwx/vlp16_decoder.hpp"

namespace lidarwx::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kBlockS = vlp16::kBlockNs * 1e-9;
constexpr double kSlotS = 2.304e-6;  // one firing slot; 48 per block
/// Mixed into the seed: the weather stage derives its streams from (seed, firing index)
/// too, and must not draw the same numbers as the scene's detection noise.
constexpr std::uint64_t kSeedSalt = 0xD1B54A32D192ED03ULL;
/// The scene's azimuth index is rebuilt for this much scene time: rebuilding costs ~0.1 ms
/// (primitives at rest keep their sectors), and a short window keeps moving objects' swept
/// sectors narrow. 0.2 s measured ~3 % faster than 0.1 s on traffic_jam (the index is
/// exact either way: the same hits).
constexpr double kIndexWindowS = 0.2;

bool finite(double v) { return std::isfinite(v); }

// Firing azimuths are whole centi-degrees (the decoder's interpolation), so their cosines
// and sines come from one shared table (576 KB, read in azimuth order) instead of libm.
const double* cos_sin_table() {
  static const std::vector<double> table = [] {
    std::vector<double> t(2U * 36000U);
    for (std::size_t i = 0; i < 36000U; ++i) {
      const double az = static_cast<double>(i) * 0.01 * kDegToRad;
      t[2U * i] = std::cos(az);
      t[2U * i + 1U] = std::sin(az);
    }
    return t;
  }();
  return table.data();
}

// A beam's direction in the world frame; inlined into the per-firing loop.
[[gnu::always_inline]] inline Vec3 beam_direction(const std::array<double, 9>& r, double cos_el,
                                                  double sin_el, double cos_az, double sin_az) {
  const double sx = cos_el * cos_az;
  const double sy = -cos_el * sin_az;
  const double sz = sin_el;
  return {r[0] * sx + r[1] * sy + r[2] * sz, r[3] * sx + r[4] * sy + r[5] * sz,
          r[6] * sx + r[7] * sy + r[8] * sz};
}

}  // namespace

bool validate(const SceneSourceConfig& c, std::string* error) {
  const char* reason = nullptr;
  if (!(c.mount_height_m > 0.0) || !finite(c.mount_height_m)) {
    reason = "the mount height must be a positive number of metres";
  } else if (!finite(c.roll_deg) || !finite(c.pitch_deg) || !finite(c.yaw_deg)) {
    reason = "roll, pitch and yaw must be finite";
  } else if (!valid_rpm(c.rpm)) {
    reason = "rpm must be within 300..1200 (the VLP-16's range)";
  } else if (c.start_azimuth_cdeg >= 36000U) {
    reason = "the start azimuth must be below 36000 cdeg";
  } else if (c.start_timestamp_us >= vlp16::kMicrosecondsPerHour) {
    reason = "the start timestamp must be below one hour (3.6e9 us)";
  } else if (!finite(c.start_time_s) || !finite(c.scene_start_s)) {
    reason = "start times must be finite";
  }
  if (reason != nullptr && error != nullptr) {
    *error = reason;
  }
  return reason == nullptr;
}

std::array<double, 9> mount_rotation(const SceneSourceConfig& config) {
  const double cr = std::cos(config.roll_deg * kDegToRad);
  const double sr = std::sin(config.roll_deg * kDegToRad);
  const double cp = std::cos(config.pitch_deg * kDegToRad);
  const double sp = std::sin(config.pitch_deg * kDegToRad);
  const double cy = std::cos(config.yaw_deg * kDegToRad);
  const double sy = std::sin(config.yaw_deg * kDegToRad);
  return {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
          sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
          -sp,     cp * sr,                cp * cr};
}

SceneSource::SceneSource(Scene scene, const SceneSourceConfig& config, std::uint32_t frames,
                         std::uint64_t seed)
    : scene_(std::move(scene)), config_(config), seed_(seed ^ kSeedSalt),
      cos_sin_cdeg_(cos_sin_table()) {
  std::string error;
  if (!validate(config, &error)) {
    throw std::invalid_argument("scene source: " + error);
  }
  cdeg_per_group_ = config.rpm / 60.0 * 36000.0 * kBlockS;
  const double rotation = static_cast<double>(frames) * 36000.0 + config.extra_cdeg;
  total_groups_ = static_cast<std::uint64_t>(std::ceil(rotation / cdeg_per_group_));

  rotation_ = mount_rotation(config);
  const LaserGeometry& g = kVlp16Geometry;
  for (std::size_t k = 0; k < vlp16::kLasers; ++k) {
    const double el = g.elevation_cdeg[k] * 0.01 * kDegToRad;
    cos_el_[k] = std::cos(el);
    sin_el_[k] = std::sin(el);
    // The decoder adds this offset to z: the beam starts above or below the frame origin.
    const double offset_m = static_cast<double>(g.vertical_offset_q[k]) * 0.002 * 0x1.0p-30;
    origin_[k] = {rotation_[2] * offset_m, rotation_[5] * offset_m,
                  config.mount_height_m + rotation_[8] * offset_m};
  }
}

void SceneSource::ray(std::uint32_t laser, double azimuth_deg, Vec3* origin, Vec3* dir) const {
  const double az = azimuth_deg * kDegToRad;
  ray(laser, std::cos(az), std::sin(az), origin, dir);
}

void SceneSource::ray(std::uint32_t laser, double cos_az, double sin_az, Vec3* origin,
                      Vec3* dir) const {
  *origin = origin_[laser];
  *dir = beam_direction(rotation_, cos_el_[laser], sin_el_[laser], cos_az, sin_az);
}

double SceneSource::group_time(std::uint64_t g) const {
  return config_.scene_start_s + static_cast<double>(g) * kBlockS;
}

std::uint16_t SceneSource::azimuth_cdeg(std::uint64_t g) const {
  const long long a = std::llround(config_.start_azimuth_cdeg +
                                   static_cast<double>(g) * cdeg_per_group_);
  return static_cast<std::uint16_t>(a % 36000);
}

bool SceneSource::next(FiringGroup& out) {
  if (group_ >= total_groups_) {
    return false;
  }
  const std::uint64_t g = group_++;
  const double t0 = group_time(g);
  if (t0 + kBlockS > index_end_s_) {
    index_end_s_ = t0 + kIndexWindowS;
    scene_.prepare(0.0, 0.0, t0, index_end_s_);
  }
  out.azimuth_cdeg = azimuth_cdeg(g);
  out.step_cdeg = static_cast<std::uint16_t>(
      (azimuth_cdeg(g + 1U) + 36000U - out.azimuth_cdeg) % 36000U);
  const std::uint64_t elapsed_ns = g * vlp16::kBlockNs;
  out.time_s = config_.start_time_s + static_cast<double>(elapsed_ns) * 1e-9;
  out.timestamp_us = static_cast<std::uint32_t>(
      (config_.start_timestamp_us + elapsed_ns / 1000U) % vlp16::kMicrosecondsPerHour);

  const SensorOptics& optics = config_.optics;
  // Cleared as one block, not firing by firing: a short fill per firing costs more than
  // the bytes it writes. cast() resets the echoes it returns, so they are declared once.
  out.firings = {};
  RayEchoes echoes;
  for (std::uint32_t k = 0; k < out.firings.size(); ++k) {
    Firing& f = out.firings[k];
    f.laser = static_cast<std::uint8_t>(k % vlp16::kLasers);
    f.elevation_deg = kVlp16Geometry.elevation_cdeg[f.laser] * 0.01;
    // The decoder's own interpolation: decoded points then lie exactly on the cast rays.
    const std::uint16_t az = vlp16::interpolate_azimuth(out.azimuth_cdeg, out.step_cdeg, k);
    f.azimuth_deg = az * 0.01;
    const Vec3& origin = origin_[f.laser];
    const Vec3 dir = beam_direction(rotation_, cos_el_[f.laser], sin_el_[f.laser],
                                    cos_sin_cdeg_[2U * az], cos_sin_cdeg_[2U * az + 1U]);
    Rng rng(seed_, g * out.firings.size() + k);
    scene_.cast(origin, dir, t0 + vlp16::firing_slot(k) * kSlotS, rng, echoes);
    for (std::size_t i = 0; i < echoes.count; ++i) {
      const SimEcho& e = echoes.echoes[i];
      const bool keep = config_.detect ? optics.detected(e.intensity, e.range_m, rng)
                                       : e.range_m > optics.overlap_start_m &&
                                             e.range_m <= optics.max_range_m;
      if (keep) {
        f.add(e);
      }
    }
  }
  return true;
}

std::unique_ptr<SceneSource> make_scene_source(const std::string& name, std::uint32_t frames,
                                               std::uint64_t seed,
                                               const SceneSourceConfig& config) {
  ScenarioType type{};
  if (!parse_scenario(name, &type)) {
    return nullptr;
  }
  Scene scene = Scene::generate(type, seed);
  SceneSourceConfig mounted = config;
  // The scenario's own mount, moved by the sensor variant's offset.
  mounted.mount_height_m = scene.info().mount_height_m + config.mount_height_offset_m;
  return std::make_unique<SceneSource>(std::move(scene), mounted, frames, seed);
}

}  // namespace lidarwx::sim
