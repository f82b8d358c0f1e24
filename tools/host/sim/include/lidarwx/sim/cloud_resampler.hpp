// Resamples point clouds of any sensor onto the VLP-16's beams and firing timing: each
// point goes to the nearest VLP-16 laser (if its elevation is within a tolerance) and to
// that laser's nearest firing at the chosen spin rate; per firing one source beam is kept
// (docs/convert.md has every rule and why). The output is a stream of firing groups for
// the PacketWriter, one revolution per input cloud, framed so that the decoder's frame
// cut at 180 deg closes every revolution as one complete frame.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "lidarwx/sim/firing.hpp"
#include "lidarwx/sim/point_cloud.hpp"
#include "lidarwx/sim/sensor_optics.hpp"

namespace lidarwx::sim {

struct ResampleConfig {
  double rpm = 600.0;  ///< 300..1200; one cloud per revolution, so the frame period is 60 / rpm
  /// A point is kept only within this elevation of a VLP-16 laser (deg). 0.4 covers a
  /// 32-beam HDL-32E (its beams lie 1/3 deg from 14 of the VLP-16's) without letting
  /// a dense sensor's neighbouring beams smear into one channel (docs/convert.md).
  double elevation_tolerance_deg = 0.4;
  /// The VLP-16's optical centre in the input's frame (m): subtracted from every point.
  double sensor_x_m = 0.0;
  double sensor_y_m = 0.0;
  double sensor_z_m = 0.0;
  /// Input intensity that maps to 255; 0..max maps linearly to the byte 0..255, values
  /// above clamp to 255.
  double intensity_max = 255.0;
  /// Range limits along the beam (m): the VLP-16 sees nothing nearer than its optics'
  /// overlap start, and its distance field ends at 65535 * 2 mm.
  double min_range_m = SensorOptics{}.overlap_start_m;
  double max_range_m = SensorOptics{}.max_range_m;
  /// The decoder's frame cut (its default, 180 deg). The stream starts 1 deg before it,
  /// so the first revolution begins at a cut; the groups before it carry no returns.
  std::uint16_t cut_azimuth_cdeg = 18000;
  std::uint32_t lead_in_cdeg = 100;
  /// Empty rotation after the last revolution: carries the stream past its closing cut
  /// by more than one packet at 1200 rpm (the packet writer drops a partial last packet).
  std::uint32_t extra_cdeg = 1100;
  double start_time_s = 1700000000.0;            ///< host clock of the first firing
  std::uint32_t start_timestamp_us = 800000000;  ///< its top-of-hour stamp
};

/// False with a one-line *error when the configuration is unusable.
bool validate(const ResampleConfig& config, std::string* error);

/// What happened to the points of one cloud.
struct ResampleStats {
  std::size_t points = 0;          ///< finite points read
  std::size_t kept = 0;            ///< echoes written into firings
  std::size_t between_beams = 0;   ///< farther than the tolerance from every VLP-16 laser
  std::size_t out_of_range = 0;    ///< nearer than min_range_m or beyond max_range_m
  std::size_t other_beam = 0;      ///< in a firing another source beam or ray was kept for
  /// Kept in an empty neighbouring firing: a spare point of the beam, about halfway between.
  std::size_t filled = 0;
  std::size_t echoes_overflow = 0;  ///< more than kMaxEchoesPerFiring echoes of one ray
  std::size_t intensity_clamped = 0;  ///< intensity above intensity_max (written as 255)

  ResampleStats& operator+=(const ResampleStats& o);
};

/// The intensity scale the converter assumes when none is given: KITTI reflectance is
/// 0..1 by definition; other formats are 0..1 if every intensity of `first` lies in 0..1,
/// else 0..255 (the Velodyne byte scale).
double default_intensity_max(const PointCloud& first);

class CloudResampler {
 public:
  using Sink = std::function<bool(const FiringGroup&)>;

  /// Throws std::invalid_argument when validate(config) fails.
  CloudResampler(const ResampleConfig& config, Sink sink);

  /// One revolution: every group whose azimuth lies in this frame's turn from cut to cut,
  /// with the cloud's points in its firings (the groups before the first cut go out
  /// first, empty). False when the sink fails.
  bool add_frame(const std::vector<CloudPoint>& points, ResampleStats* stats);
  /// The empty groups past the last cut. False when the sink fails.
  bool finish();

  std::uint64_t groups() const { return next_group_; }
  std::uint32_t frames() const { return frame_; }

 private:
  struct GroupTiming {
    long long unwrapped_cdeg;  ///< azimuth without wrapping, from 0 at the stream start
    std::uint16_t azimuth_cdeg;
    std::uint16_t step_cdeg;
  };
  GroupTiming timing(std::uint64_t g) const;
  /// A group with its timing and 32 empty firings.
  FiringGroup make_group(std::uint64_t g) const;
  /// Sends empty groups while their unwrapped azimuth is below end_cdeg.
  bool emit_empty_until(long long end_cdeg);

  ResampleConfig config_;
  Sink sink_;
  double cdeg_per_group_ = 0.0;
  std::uint64_t next_group_ = 0;
  std::uint32_t frame_ = 0;
};

}  // namespace lidarwx::sim
