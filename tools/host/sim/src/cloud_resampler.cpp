#include "lidarwx/sim/cloud_resampler.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "lidarwx/sensor_model.hpp"
#include "lidarwx/sim/scene_source.hpp"
#include "lidarwx/vlp16_decoder.hpp"

namespace lidarwx::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadToDeg = 180.0 / kPi;
constexpr long long kTurn = 36000;
/// Points of one cell this close in elevation (deg) come from one source beam: dense
/// sensors space their beams 0.3 deg or more apart, a beam's own points scatter far less.
constexpr double kSameBeamDeg = 0.05;
/// Points this close in azimuth and elevation (deg) are echoes of one source firing
/// (dual- or multi-return inputs); any other point of the cell is a neighbouring firing.
constexpr double kSameRayDeg = 0.01;

/// A spare point moves to an empty neighbouring firing only this near to it, as a
/// fraction of the gap between the two firings (0.55: halfway, plus rounding).
constexpr double kFillFractionOfGap = 0.55;

long long floor_mod(long long a, long long m) { return ((a % m) + m) % m; }

double laser_offset_m(std::size_t laser) {
  return static_cast<double>(kVlp16Geometry.vertical_offset_q[laser]) * 0.002 * 0x1.0p-30;
}

double laser_elevation_deg(std::size_t laser) { return kVlp16Geometry.elevation_cdeg[laser] * 0.01; }

/// Laser (packet channel) whose elevation is nearest: the VLP-16's lie at odd degrees.
std::size_t nearest_laser(double elevation_deg) {
  const double step = std::round((std::clamp(elevation_deg, -15.0, 15.0) + 15.0) / 2.0);
  const auto wanted = static_cast<std::int16_t>(-1500 + 200 * static_cast<int>(step));
  for (std::size_t k = 0; k < vlp16::kLasers; ++k) {
    if (kVlp16Geometry.elevation_cdeg[k] == wanted) {
      return k;
    }
  }
  return 0;  // unreachable: every odd degree in -15..15 is a laser
}

struct Candidate {
  double range_m;
  double intensity_byte;
  double azimuth_cdeg;  ///< unwrapped, in the frame's coordinates
  double elevation_deg;  ///< from the laser's own origin
};

bool same_ray(const Candidate& a, const Candidate& b) {
  return std::fabs(a.azimuth_cdeg - b.azimuth_cdeg) <= kSameRayDeg * 100.0 &&
         std::fabs(a.elevation_deg - b.elevation_deg) <= kSameRayDeg;
}

/// Index of the point a firing keeps: of the source beam nearest in elevation to the laser
/// (its points within kSameBeamDeg), the one nearest in azimuth to the firing; -1 if none.
int choose_primary(const std::vector<Candidate>& cell, double firing_cdeg, double laser_el) {
  if (cell.empty()) {
    return -1;
  }
  const auto by_elevation = [laser_el](const Candidate& a, const Candidate& b) {
    return std::fabs(a.elevation_deg - laser_el) < std::fabs(b.elevation_deg - laser_el);
  };
  const double beam_el = std::min_element(cell.begin(), cell.end(), by_elevation)->elevation_deg;
  int best = -1;
  for (std::size_t i = 0; i < cell.size(); ++i) {
    const Candidate& c = cell[i];
    if (std::fabs(c.elevation_deg - beam_el) <= kSameBeamDeg &&
        (best < 0 || std::fabs(c.azimuth_cdeg - firing_cdeg) <
                         std::fabs(cell[static_cast<std::size_t>(best)].azimuth_cdeg - firing_cdeg))) {
      best = static_cast<int>(i);
    }
  }
  return best;
}

/// One firing of one laser in the frame: where it points and which group record it is.
struct FiringSlot {
  long long azimuth_cdeg;  ///< unwrapped
  std::size_t group;       ///< index into the frame's groups
  std::size_t record;      ///< 0..31
};

}  // namespace

ResampleStats& ResampleStats::operator+=(const ResampleStats& o) {
  points += o.points;
  kept += o.kept;
  between_beams += o.between_beams;
  out_of_range += o.out_of_range;
  other_beam += o.other_beam;
  filled += o.filled;
  echoes_overflow += o.echoes_overflow;
  intensity_clamped += o.intensity_clamped;
  return *this;
}

bool validate(const ResampleConfig& c, std::string* error) {
  const char* reason = nullptr;
  if (!valid_rpm(c.rpm)) {
    reason = "rpm must be within 300..1200 (the VLP-16's range)";
  } else if (!(c.elevation_tolerance_deg > 0.0 && c.elevation_tolerance_deg <= 1.0)) {
    reason = "the elevation tolerance must be within (0, 1] deg (half the VLP-16's 2 deg spacing)";
  } else if (!std::isfinite(c.sensor_x_m) || !std::isfinite(c.sensor_y_m) ||
             !std::isfinite(c.sensor_z_m)) {
    reason = "the sensor position must be finite";
  } else if (!(c.intensity_max > 0.0) || !std::isfinite(c.intensity_max)) {
    reason = "the intensity maximum must be a positive number";
  } else if (!(c.min_range_m >= 0.0 && c.min_range_m < c.max_range_m && c.max_range_m <= 131.07)) {
    reason = "the range limits must satisfy 0 <= min < max <= 131.07 m (65535 * 2 mm)";
  } else if (c.cut_azimuth_cdeg >= kTurn) {
    reason = "the cut azimuth must be below 36000 cdeg";
  } else if (c.start_timestamp_us >= vlp16::kMicrosecondsPerHour) {
    reason = "the start timestamp must be below one hour (3.6e9 us)";
  } else if (!std::isfinite(c.start_time_s)) {
    reason = "the start time must be finite";
  }
  if (reason != nullptr && error != nullptr) {
    *error = reason;
  }
  return reason == nullptr;
}

double default_intensity_max(const PointCloud& first) {
  if (first.format == CloudFormat::kitti_bin) {
    return 1.0;
  }
  for (const CloudPoint& p : first.points) {
    if (p.intensity > 1.0) {
      return 255.0;
    }
  }
  return 1.0;
}

CloudResampler::CloudResampler(const ResampleConfig& config, Sink sink)
    : config_(config), sink_(std::move(sink)) {
  std::string error;
  if (!validate(config, &error)) {
    throw std::invalid_argument("cloud resampler: " + error);
  }
  cdeg_per_group_ = config.rpm / 60.0 * 36000.0 * vlp16::kBlockNs * 1e-9;
}

CloudResampler::GroupTiming CloudResampler::timing(std::uint64_t g) const {
  auto unwrapped = [this](std::uint64_t i) {
    return static_cast<long long>(config_.cut_azimuth_cdeg) -
           static_cast<long long>(config_.lead_in_cdeg) +
           std::llround(static_cast<double>(i) * cdeg_per_group_);
  };
  const long long u = unwrapped(g);
  GroupTiming t{};
  t.unwrapped_cdeg = u;
  t.azimuth_cdeg = static_cast<std::uint16_t>(floor_mod(u, kTurn));
  t.step_cdeg = static_cast<std::uint16_t>(unwrapped(g + 1U) - u);
  return t;
}

FiringGroup CloudResampler::make_group(std::uint64_t g) const {
  const GroupTiming t = timing(g);
  FiringGroup out;
  out.azimuth_cdeg = t.azimuth_cdeg;
  out.step_cdeg = t.step_cdeg;
  const std::uint64_t elapsed_ns = g * vlp16::kBlockNs;
  out.time_s = config_.start_time_s + static_cast<double>(elapsed_ns) * 1e-9;
  out.timestamp_us = static_cast<std::uint32_t>((config_.start_timestamp_us + elapsed_ns / 1000U) %
                                                vlp16::kMicrosecondsPerHour);
  for (std::uint32_t k = 0; k < out.firings.size(); ++k) {
    Firing& f = out.firings[k];
    f.laser = static_cast<std::uint8_t>(k % vlp16::kLasers);
    f.elevation_deg = laser_elevation_deg(f.laser);
    f.azimuth_deg = vlp16::interpolate_azimuth(t.azimuth_cdeg, t.step_cdeg, k) * 0.01;
  }
  return out;
}

bool CloudResampler::emit_empty_until(long long end_cdeg) {
  while (timing(next_group_).unwrapped_cdeg < end_cdeg) {
    if (!sink_(make_group(next_group_++))) {
      return false;
    }
  }
  return true;
}

bool CloudResampler::add_frame(const std::vector<CloudPoint>& points, ResampleStats* stats) {
  const long long begin = config_.cut_azimuth_cdeg + kTurn * frame_;
  const long long end = begin + kTurn;
  ++frame_;
  if (!emit_empty_until(begin)) {
    return false;
  }
  // The frame's groups, and per laser its firings in azimuth order.
  std::vector<FiringGroup> groups;
  std::vector<std::vector<FiringSlot>> slots(vlp16::kLasers);
  for (; timing(next_group_).unwrapped_cdeg < end; ++next_group_) {
    const GroupTiming t = timing(next_group_);
    for (std::size_t k = 0; k < vlp16::kRecordsPerBlock; ++k) {
      const long long az = vlp16::interpolate_azimuth(t.azimuth_cdeg, t.step_cdeg,
                                                      static_cast<std::uint32_t>(k));
      slots[k % vlp16::kLasers].push_back(
          {t.unwrapped_cdeg + floor_mod(az - t.azimuth_cdeg, kTurn), groups.size(), k});
    }
    groups.push_back(make_group(next_group_));
  }

  // Each point to its laser and that laser's nearest firing.
  ResampleStats s;
  std::vector<std::vector<std::vector<Candidate>>> cells(vlp16::kLasers);
  for (std::size_t k = 0; k < vlp16::kLasers; ++k) {
    cells[k].resize(slots[k].size());
  }
  const double tolerance = config_.elevation_tolerance_deg;
  for (const CloudPoint& in : points) {
    ++s.points;
    const double x = in.x - config_.sensor_x_m;
    const double y = in.y - config_.sensor_y_m;
    const double z = in.z - config_.sensor_z_m;
    const double rho = std::hypot(x, y);
    const std::size_t laser = nearest_laser(std::atan2(z, rho) * kRadToDeg);
    // Range and elevation from the laser's own origin, as the decoder places its points.
    const double zl = z - laser_offset_m(laser);
    const double range = std::hypot(rho, zl);
    if (range < config_.min_range_m || range > config_.max_range_m) {
      ++s.out_of_range;
      continue;
    }
    const double elevation = std::atan2(zl, rho) * kRadToDeg;
    if (std::fabs(elevation - laser_elevation_deg(laser)) > tolerance) {
      ++s.between_beams;
      continue;
    }
    double azimuth = std::atan2(-y, x) * kRadToDeg * 100.0;  // Velodyne: clockwise from +x
    azimuth = std::fmod(azimuth - config_.cut_azimuth_cdeg + 3.0 * kTurn, static_cast<double>(kTurn));
    const double unwrapped = static_cast<double>(begin) + azimuth;
    const std::vector<FiringSlot>& list = slots[laser];
    if (list.empty()) {
      continue;  // unreachable: a turn holds hundreds of groups
    }
    auto it = std::lower_bound(list.begin(), list.end(), unwrapped,
                               [](const FiringSlot& f, double a) {
                                 return static_cast<double>(f.azimuth_cdeg) < a;
                               });
    if (it == list.end() ||
        (it != list.begin() && unwrapped - static_cast<double>((it - 1)->azimuth_cdeg) <
                                   static_cast<double>(it->azimuth_cdeg) - unwrapped)) {
      --it;
    }
    double byte = std::max(0.0, in.intensity) / config_.intensity_max * 255.0;
    if (byte > 255.0) {
      ++s.intensity_clamped;
      byte = 255.0;
    }
    cells[laser][static_cast<std::size_t>(it - list.begin())].push_back(
        {range, byte, unwrapped, elevation});
  }

  // Per firing: the source beam nearest in elevation, its point nearest in azimuth, and
  // that ray's echoes. A VLP-16 firing sees one beam's worth of the scene; mixing beams or
  // neighbouring source firings would invent dual returns and isolated points.
  for (std::size_t laser = 0; laser < vlp16::kLasers; ++laser) {
    std::vector<std::vector<Candidate>>& row = cells[laser];
    const std::vector<FiringSlot>& list = slots[laser];
    std::vector<int> primary(row.size());
    for (std::size_t i = 0; i < row.size(); ++i) {
      primary[i] = choose_primary(row[i], static_cast<double>(list[i].azimuth_cdeg),
                                  laser_elevation_deg(laser));
    }
    // A source beam that fires slightly faster than the VLP-16 leaves some firings with two
    // points of the beam and a neighbour with none (firing azimuths are whole centi-
    // degrees, so their gaps vary). The spare point goes to the empty neighbour when it
    // lies between the two, not much past halfway: what that firing would have seen.
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (!row[i].empty()) {
        continue;
      }
      const double az = static_cast<double>(list[i].azimuth_cdeg);
      std::size_t from = 0;
      std::size_t best = 0;
      double best_d = 0.0;
      for (const std::size_t j : {i - 1, i + 1}) {
        if (j >= row.size() || primary[j] < 0) {
          continue;  // i - 1 wraps to SIZE_MAX at i == 0
        }
        const double gap = static_cast<double>(list[j].azimuth_cdeg) - az;
        const Candidate& p = row[j][static_cast<std::size_t>(primary[j])];
        for (std::size_t c = 0; c < row[j].size(); ++c) {
          const Candidate& q = row[j][c];
          const double d = std::fabs(q.azimuth_cdeg - az);
          const bool between = (q.azimuth_cdeg - az) * gap > 0.0;
          if (static_cast<int>(c) != primary[j] && between &&
              d <= kFillFractionOfGap * std::fabs(gap) &&
              std::fabs(q.elevation_deg - p.elevation_deg) <= kSameBeamDeg &&
              !same_ray(q, p) && (best_d == 0.0 || d < best_d)) {
            from = j;
            best = c;
            best_d = d;
          }
        }
      }
      if (best_d > 0.0) {
        row[i].push_back(row[from][best]);
        row[from].erase(row[from].begin() + static_cast<std::ptrdiff_t>(best));
        if (static_cast<int>(best) < primary[from]) {
          --primary[from];
        }
        primary[i] = 0;
        ++s.filled;
      }
    }
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (primary[i] < 0) {
        continue;
      }
      const Candidate& p = row[i][static_cast<std::size_t>(primary[i])];
      Firing& firing = groups[list[i].group].firings[list[i].record];
      for (const Candidate& c : row[i]) {
        if (!same_ray(c, p)) {
          ++s.other_beam;
        } else if (firing.add(target_echo(c.range_m, c.intensity_byte))) {
          ++s.kept;
        } else {
          ++s.echoes_overflow;
        }
      }
    }
  }
  for (const FiringGroup& g : groups) {
    if (!sink_(g)) {
      return false;
    }
  }
  if (stats != nullptr) {
    *stats = s;
  }
  return true;
}

bool CloudResampler::finish() {
  return emit_empty_until(config_.cut_azimuth_cdeg + kTurn * frame_ +
                          static_cast<long long>(config_.extra_cdeg));
}

}  // namespace lidarwx::sim
