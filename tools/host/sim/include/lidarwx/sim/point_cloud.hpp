// Point clouds from other sensors, as files: KITTI-style float32 .bin, CSV with a header,
// PCD v0.7 (ASCII and binary). One file holds one revolution (docs/convert.md).
#pragma once

#include <string>
#include <vector>

namespace lidarwx::sim {

/// One point in the input's own frame and units: metres, REP-103 (x forward, y left,
/// z up), intensity on the input's scale (0..1 for KITTI, often 0..255 elsewhere).
struct CloudPoint {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double intensity = 0.0;
};

enum class CloudFormat { kitti_bin, csv, pcd };

struct PointCloud {
  CloudFormat format = CloudFormat::kitti_bin;
  std::vector<CloudPoint> points;
  /// Points with a non-finite coordinate (no return in organised clouds): skipped.
  std::size_t non_finite = 0;
};

/// The format a path names by its extension (.bin, .csv, .pcd, any case); false otherwise.
bool cloud_format_from_path(const std::string& path, CloudFormat* format);

/// Reads one file. False with *error = "PATH: reason" (one line: the reason names the
/// line number for text formats) when the file is missing, unreadable or malformed.
bool read_point_cloud(const std::string& path, PointCloud* cloud, std::string* error);

/// The input files of a conversion: each path as given, or the point-cloud files of a
/// directory (by extension), sorted by name. False with *error = "PATH: reason".
bool list_cloud_files(const std::vector<std::string>& inputs, std::vector<std::string>* files,
                      std::string* error);

}  // namespace lidarwx::sim
