#include "pipeline_options.hpp"

#include <cmath>
#include <cstdio>
#include <map>

namespace lidarwx::cli {

CLI::Validator finite_in(double lo, double hi) {
  char range[64];
  std::snprintf(range, sizeof range, "%g..%g", lo, hi);
  const std::string text = range;
  return CLI::Validator(
      [lo, hi, text](std::string& input) {
        double value = 0;
        if (!CLI::detail::lexical_cast(input, value) || !std::isfinite(value) || value < lo ||
            value > hi) {
          return "'" + input + "' is not a number in " + text;
        }
        return std::string();
      },
      "NUMBER in " + text);
}

CLI::Validator integer_in(long long lo, long long hi) {
  const std::string text = std::to_string(lo) + ".." + std::to_string(hi);
  return CLI::Validator(
      [lo, hi, text](std::string& input) {
        long long value = 0;
        if (!CLI::detail::lexical_cast(input, value) || value < lo || value > hi) {
          return "'" + input + "' is not an integer in " + text;
        }
        return std::string();
      },
      "INTEGER in " + text);
}

void add_pipeline_options(CLI::App& app, PipelineOptions& o, bool with_roi) {
  app.add_option("--sensor", o.sensor, "Sensor model: auto, vlp16, puck-hires")
      ->check(CLI::IsMember({"auto", "vlp16", "puck-hires"}))
      ->capture_default_str();
  app.add_option("--return-mode", o.return_mode,
                 "Return mode: auto (from the packet), strongest, last, dual")
      ->check(CLI::IsMember({"auto", "strongest", "last", "dual"}))
      ->capture_default_str();
  app.add_option("--port", o.port, "UDP destination port of data packets")
      ->check(CLI::Range(1, 65535))
      ->capture_default_str();
  app.add_option("--cut-azimuth", o.cut_azimuth_deg,
                 "Velodyne azimuth (deg) where frames are cut; 180 = behind the vehicle")
      ->check(finite_in(0.0, 359.99))
      ->capture_default_str();
  if (!with_roi) {
    return;
  }
  app.add_option("--dual-counting", o.dual_counting,
                 "Identical dual returns: paper (echo 1 and 2) or distinct (once, echo 1)")
      ->check(CLI::IsMember({"paper", "distinct"}))
      ->capture_default_str();
  app.add_option("--roi-x-min", o.roi_x_min, "ROI lower x bound, m (forward)")->capture_default_str();
  app.add_option("--roi-x-max", o.roi_x_max, "ROI upper x bound, m")->capture_default_str();
  app.add_option("--roi-y-min", o.roi_y_min, "ROI lower y bound, m (left)")->capture_default_str();
  app.add_option("--roi-y-max", o.roi_y_max, "ROI upper y bound, m")->capture_default_str();
  app.add_option("--roi-z-min", o.roi_z_min, "ROI lower z bound, m (up)")->capture_default_str();
  app.add_option("--roi-z-max", o.roi_z_max, "ROI upper z bound, m")->capture_default_str();
  app.add_option("--roi-min-range", o.roi_min_range, "ROI minimum beam range, m")
      ->capture_default_str();
}

namespace {
bool to_mm(double metres, const char* name, std::int32_t* out, std::string* error) {
  if (!std::isfinite(metres) || std::fabs(metres) > 200.0) {
    *error = std::string(name) + ": must lie within +-200 m";
    return false;
  }
  *out = static_cast<std::int32_t>(std::lround(metres * 1000.0));
  return true;
}
}  // namespace

bool make_config(const PipelineOptions& o, PipelineConfig* config, std::string* error) {
  PipelineConfig c;
  static const std::map<std::string, SensorModel> sensors = {
      {"auto", SensorModel::unknown}, {"vlp16", SensorModel::vlp16},
      {"puck-hires", SensorModel::puck_hires}};
  static const std::map<std::string, vlp16::ReturnModeSetting> modes = {
      {"auto", vlp16::ReturnModeSetting::from_packet},
      {"strongest", vlp16::ReturnModeSetting::strongest},
      {"last", vlp16::ReturnModeSetting::last},
      {"dual", vlp16::ReturnModeSetting::dual}};
  c.sensor = sensors.at(o.sensor);
  c.return_mode = modes.at(o.return_mode);
  c.dual_counting = o.dual_counting == "distinct" ? DualCounting::distinct : DualCounting::paper;
  c.cut_azimuth_cdeg = static_cast<std::uint16_t>(std::lround(o.cut_azimuth_deg * 100.0) % 36000);
  std::int32_t min_range = 0;
  if (!to_mm(o.roi_x_min, "--roi-x-min", &c.roi.x_min_mm, error) ||
      !to_mm(o.roi_x_max, "--roi-x-max", &c.roi.x_max_mm, error) ||
      !to_mm(o.roi_y_min, "--roi-y-min", &c.roi.y_min_mm, error) ||
      !to_mm(o.roi_y_max, "--roi-y-max", &c.roi.y_max_mm, error) ||
      !to_mm(o.roi_z_min, "--roi-z-min", &c.roi.z_min_mm, error) ||
      !to_mm(o.roi_z_max, "--roi-z-max", &c.roi.z_max_mm, error) ||
      !to_mm(o.roi_min_range, "--roi-min-range", &min_range, error)) {
    return false;
  }
  if (min_range < 0) {
    *error = "--roi-min-range: must not be negative";
    return false;
  }
  c.roi.min_range_mm = static_cast<std::uint32_t>(min_range);
  if (validate(c) != Status::ok) {
    *error = "the ROI is empty: each minimum must not exceed its maximum";
    return false;
  }
  *config = c;
  return true;
}

host::CaptureOptions capture_options(const PipelineOptions& o) {
  host::CaptureOptions c;
  c.data_port = static_cast<std::uint16_t>(o.port);
  return c;
}

}  // namespace lidarwx::cli
