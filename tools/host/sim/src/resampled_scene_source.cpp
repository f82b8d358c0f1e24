#include "lidarwx/sim/resampled_scene_source.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lidarwx::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr std::uint64_t kSeedSalt = 0x2545F4914F6CDD1DULL;
constexpr double kIndexWindowS = 0.1;  // as SceneSource: the scene's time index window

void linear_beams(double first, double step, int count, std::vector<double>* out) {
  for (int i = 0; i < count; ++i) {
    out->push_back(first + step * i);
  }
}

}  // namespace

std::vector<double> beam_elevations_deg(BeamLayout layout) {
  std::vector<double> el;
  switch (layout) {
    case BeamLayout::vlp16: linear_beams(-15.0, 2.0, 16, &el); break;
    // HDL-32E manual: -30.67 to +10.67 deg in 4/3 deg steps.
    case BeamLayout::hdl32e: linear_beams(-30.67, 4.0 / 3.0, 32, &el); break;
    // HDL-64E S2 datasheet: upper block +2 to -8.33 deg (1/3 deg), lower block -8.83 to
    // -24.33 deg (1/2 deg).
    case BeamLayout::hdl64e:
      linear_beams(-8.0 - 1.0 / 3.0, 1.0 / 3.0, 32, &el);
      linear_beams(-24.33, 0.5, 32, &el);
      break;
    // VLS-128 manual: -25 to +15 deg, densest (about 0.11 deg) around the horizon. An
    // approximation of the table: 64 beams at 0.11 deg over -4..+2.93 deg, 32 below
    // (-25..-4.5) and 32 above (+3.3..+15).
    case BeamLayout::vls128:
      linear_beams(-25.0, 20.5 / 31.0, 32, &el);
      linear_beams(-4.0, 0.11, 64, &el);
      linear_beams(3.3, 11.7 / 31.0, 32, &el);
      break;
  }
  return el;
}

std::uint32_t columns_per_revolution(BeamLayout layout, double rpm) {
  // Azimuth resolution at 600 rpm: HDL-32E 0.16 deg, HDL-64E 0.1728 deg, VLS-128 0.2 deg,
  // VLP-16 0.2 deg; the firing rate is fixed, so the step grows with the spin rate.
  double step_deg = 0.2;
  switch (layout) {
    case BeamLayout::hdl32e: step_deg = 0.16; break;
    case BeamLayout::hdl64e: step_deg = 0.1728; break;
    default: break;
  }
  return static_cast<std::uint32_t>(std::lround(360.0 / (step_deg * rpm / 600.0)));
}

ResampledSceneSource::ResampledSceneSource(Scene scene, BeamLayout layout,
                                           const SceneSourceConfig& config, std::uint32_t frames,
                                           std::uint64_t seed, const WeatherModel& weather,
                                           std::uint64_t weather_seed)
    : scene_(std::move(scene)), config_(config), elevations_deg_(beam_elevations_deg(layout)),
      columns_(columns_per_revolution(layout, config.rpm)), frames_(frames),
      seed_(seed ^ kSeedSalt), weather_(weather), weather_seed_(weather_seed),
      rotation_(mount_rotation(config)) {
  std::string error;
  if (!validate(config, &error)) {
    throw std::invalid_argument("resampled scene source: " + error);
  }
  ResampleConfig rc;
  rc.rpm = config.rpm;
  rc.start_time_s = config.start_time_s;
  rc.start_timestamp_us = config.start_timestamp_us;
  rc.min_range_m = config.optics.overlap_start_m;
  rc.max_range_m = config.optics.max_range_m;
  resampler_ = std::make_unique<CloudResampler>(rc, [this](const FiringGroup& g) {
    queue_.push_back(g);
    return true;
  });
}

void ResampledSceneSource::cast_revolution(std::uint32_t rev, std::vector<CloudPoint>* points) {
  points->clear();
  const double period_s = 60.0 / config_.rpm;
  const SensorOptics& optics = config_.optics;
  const auto beams = static_cast<std::uint32_t>(elevations_deg_.size());
  const Vec3 origin{0.0, 0.0, config_.mount_height_m};
  const std::array<double, 9>& r = rotation_;
  for (std::uint32_t c = 0; c < columns_; ++c) {
    const double t = config_.scene_start_s +
                     period_s * (rev + static_cast<double>(c) / static_cast<double>(columns_));
    if (t > index_end_s_) {
      index_end_s_ = t + kIndexWindowS;
      scene_.prepare(0.0, 0.0, t, index_end_s_);
    }
    // Start at the frame cut (180 deg) as the resampler's revolutions do.
    const double az_deg = 180.0 + 360.0 * static_cast<double>(c) / static_cast<double>(columns_);
    const double ca = std::cos(az_deg * kDegToRad);
    const double sa = std::sin(az_deg * kDegToRad);
    for (std::uint32_t b = 0; b < beams; ++b) {
      const double el = elevations_deg_[b] * kDegToRad;
      const double sx = std::cos(el) * ca;
      const double sy = -std::cos(el) * sa;  // Velodyne azimuth is clockwise
      const double sz = std::sin(el);
      const Vec3 dir{r[0] * sx + r[1] * sy + r[2] * sz, r[3] * sx + r[4] * sy + r[5] * sz,
                     r[6] * sx + r[7] * sy + r[8] * sz};
      const std::uint64_t id = (static_cast<std::uint64_t>(rev) * columns_ + c) * beams + b;
      Rng rng(seed_, id);
      RayEchoes echoes;
      scene_.cast(origin, dir, t, rng, echoes);
      Firing f;
      f.elevation_deg = elevations_deg_[b];
      f.azimuth_deg = az_deg;
      for (std::size_t i = 0; i < echoes.count; ++i) {
        const SimEcho& e = echoes.echoes[i];
        if (optics.detected(e.intensity, e.range_m, rng)) {
          f.add(e);
        }
      }
      Rng weather_rng(weather_seed_, id);
      weather_.apply(f, weather_rng);
      for (std::uint8_t i = 0; i < f.count; ++i) {
        const double range = f.echoes[i].range_m;
        points->push_back(CloudPoint{range * sx, range * sy, range * sz,
                                     std::min(255.0, f.echoes[i].intensity)});
      }
    }
  }
}

bool ResampledSceneSource::next(FiringGroup& out) {
  while (queue_.empty()) {
    if (rev_ < frames_) {
      std::vector<CloudPoint> points;
      cast_revolution(rev_++, &points);
      ResampleStats stats;
      resampler_->add_frame(points, &stats);
    } else if (!finished_) {
      finished_ = true;
      resampler_->finish();
    } else {
      return false;
    }
  }
  out = queue_.front();
  queue_.pop_front();
  return true;
}

}  // namespace lidarwx::sim
