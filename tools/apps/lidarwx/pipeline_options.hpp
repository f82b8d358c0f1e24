// Command-line options shared by every subcommand that runs the pipeline on a recording.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "lidarwx/linux/capture_reader.hpp"
#include "lidarwx/sensor_pipeline.hpp"

namespace lidarwx::cli {

struct PipelineOptions {
  std::string sensor = "auto";
  std::string return_mode = "auto";
  std::string dual_counting = "paper";
  double roi_x_min = 0.0, roi_x_max = 20.0;
  double roi_y_min = -1.5, roi_y_max = 1.5;
  double roi_z_min = -200.0, roi_z_max = 200.0;
  double roi_min_range = 0.0;
  double cut_azimuth_deg = 180.0;
  unsigned port = 2368;
};

/// A CLI11 check: a finite number in [lo, hi]. CLI11's Range lets "nan" through (every
/// comparison with NaN is false) and its NonNegativeNumber prints DBL_MAX in full.
CLI::Validator finite_in(double lo, double hi);
/// A CLI11 check: an integer in [lo, hi].
CLI::Validator integer_in(long long lo, long long hi);

/// Registers the sensor options (and, with `with_roi`, the ROI options) on a subcommand.
void add_pipeline_options(CLI::App& app, PipelineOptions& options, bool with_roi);

/// Builds and validates the configuration; on error sets *error to a one-line message.
bool make_config(const PipelineOptions& options, PipelineConfig* config, std::string* error);

host::CaptureOptions capture_options(const PipelineOptions& options);

}  // namespace lidarwx::cli
