#include "lidarwx/sim/simulation.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "lidarwx/sensor_pipeline.hpp"
#include "lidarwx/sim/packet_writer.hpp"
#include "lidarwx/sim/pcap_writer.hpp"
#include "lidarwx/sim/recording_source.hpp"
#include "lidarwx/sim/resampled_scene_source.hpp"
#include "lidarwx/sim/scene_source.hpp"

namespace lidarwx::sim {
namespace {

// Reads the written pcap back through the library, as a user of the file would, and
// writes one label row per frame the library cuts from it.
bool write_labels(const SimulationSpec& spec, SimulationResult* result, std::string* error) {
  // Streamed: one datagram at a time, no copy of the whole file.
  auto reader = host::CaptureReader::open(spec.output_path, host::CaptureOptions{}, error);
  if (!reader) {
    return false;
  }
  static SensorPipeline pipeline;
  PipelineConfig config;
  config.sensor = SensorModel::vlp16;
  if (!spec.compute_features) {
    // A 1 mm box in a far corner: the ROI prefilter rejects nearly every return at once,
    // while the frame cuts, which the labels need, stay the same.
    config.roi = RoiBox{-200000, -199999, 199999, 200000, -200000, 200000, 0};
  }
  if (pipeline.configure(config) != Status::ok) {
    *error = "internal: pipeline configuration";
    return false;
  }
  const std::string path = labels_path(spec.output_path);
  const std::string partial = path + ".partial";
  std::ofstream out(partial);
  if (!out) {
    *error = path + ": cannot write";
    return false;
  }
  const bool fog = spec.condition.kind == WeatherCondition::Kind::fog;
  const bool rain = spec.condition.kind == WeatherCondition::Kind::rain;
  const std::string source = spec.input_path.empty() ? "scene" : spec.input_path;
  const std::string scene = spec.input_path.empty() ? spec.scene : "recording";
  out << "frame,start_time,complete,condition,mor_m,rain_mm_h,seed,source,scene,return_mode\n";
  auto row = [&](const FrameResult& f) {
    char line[512];
    std::snprintf(line, sizeof line, "%u,%.6f,%d,%s,%g,%g,%llu,%s,%s,%s\n", f.info.index,
                  static_cast<double>(f.info.start_time_us) * 1e-6, f.info.complete ? 1 : 0,
                  to_string(spec.condition.kind), fog ? spec.condition.mor_m : 0.0,
                  rain ? spec.condition.rain_mm_h : 0.0,
                  static_cast<unsigned long long>(spec.seed), source.c_str(), scene.c_str(),
                  vlp16::to_string(spec.output_mode));
    out << line;
    ++result->frames;
    result->complete_frames += f.info.complete ? 1U : 0U;
    if (spec.compute_features) {
      result->frame_results.push_back(f);
    }
  };
  host::Datagram d;
  while (reader->next(&d)) {
    const DatagramOutcome o = pipeline.process_datagram(d.data, d.size, d.host_time_us);
    for (std::uint8_t i = 0; i < o.frames_completed; ++i) row(pipeline.completed_frame(i));
  }
  if (!reader->error().empty()) {
    out.close();
    std::remove(partial.c_str());
    *error = spec.output_path + ": " + reader->error();
    return false;
  }
  if (pipeline.flush() == 1) row(pipeline.completed_frame(0));
  out.close();
  if (!out || std::rename(partial.c_str(), path.c_str()) != 0) {
    std::remove(partial.c_str());
    *error = path + ": cannot write";
    return false;
  }
  return true;
}

}  // namespace

std::string labels_path(const std::string& output_path) { return output_path + ".labels.csv"; }

bool validate(const SimulationSpec& spec, std::string* error) {
  if (spec.output_path.empty()) {
    *error = "--out: an output file is required";
    return false;
  }
  if (spec.input_path.empty()) {
    if (!is_scenario(spec.scene)) {
      *error = "--scene: unknown scene '" + spec.scene + "' (known: " + scenario_names() + ")";
      return false;
    }
    if (spec.frames == 0) {
      *error = "--frames: must be at least 1";
      return false;
    }
    if (!valid_rpm(spec.rpm)) {
      *error = "--rpm: must be within 300..1200 (the VLP-16's range)";
      return false;
    }
  }
  if (!spec.input_path.empty() && spec.sensor.layout != BeamLayout::vlp16) {
    *error = "sensor layout: another beam layout is only for a generated scene";
    return false;
  }
  if (spec.condition.kind == WeatherCondition::Kind::fog &&
      !(spec.condition.mor_m > 0.0 && std::isfinite(spec.condition.mor_m))) {
    *error = "--fog: the MOR must be a positive number of metres";
    return false;
  }
  if (spec.condition.kind == WeatherCondition::Kind::rain &&
      !(spec.condition.rain_mm_h >= 0.0 && std::isfinite(spec.condition.rain_mm_h))) {
    *error = "--rain: the rate must be a non-negative number of mm/h";
    return false;
  }
  return true;
}

bool simulate(const SimulationSpec& spec, SimulationResult* result, std::string* error,
              const std::function<void(double)>& progress) {
  if (!validate(spec, error)) {
    return false;
  }
  *result = SimulationResult{};
  RecordingSource recording;
  std::unique_ptr<SceneSource> scene;
  std::unique_ptr<ResampledSceneSource> resampled;
  std::uint8_t product = static_cast<std::uint8_t>(vlp16::ProductId::vlp16);
  const WeatherModel weather(spec.condition, spec.physics);
  if (!spec.input_path.empty()) {
    if (!recording.open(spec.input_path, spec.capture, SensorModel::unknown, error)) {
      return false;
    }
    product = recording.product();
  } else {
    SceneSourceConfig config;
    config.rpm = spec.rpm;
    config.optics = spec.physics.optics();
    config.mount_height_offset_m = spec.sensor.mount_height_offset_m;
    config.pitch_deg = spec.sensor.pitch_deg;
    scene = make_scene_source(spec.scene, spec.frames,
                              spec.scene_seed != 0 ? spec.scene_seed : spec.seed, config);
    if (spec.sensor.layout != BeamLayout::vlp16) {
      // The same scene and mount, ray-cast by the other sensor, weather in its geometry.
      resampled = std::make_unique<ResampledSceneSource>(
          scene->scene(), spec.sensor.layout, scene->config(), spec.frames,
          spec.scene_seed != 0 ? spec.scene_seed : spec.seed, weather, spec.seed);
      scene.reset();
    }
  }
  PcapWriter pcap;
  if (!pcap.open(spec.output_path, error)) {
    return false;
  }
  PacketWriter writer(spec.output_mode, product,
                      [&pcap](const std::uint8_t* p, std::size_t n, double t) {
                        return pcap.write(p, n, t);
                      });
  FiringGroup group;
  // Checked once, not per firing: the default variant reports what it receives.
  const bool calibrate = !spec.sensor.is_identity_calibration();
  double first_time = 0.0;
  double last_time = 0.0;
  const double expected_groups = scene ? static_cast<double>(scene->total_groups()) : 0.0;
  for (;;) {
    const bool more = resampled ? resampled->next(group)
                      : scene   ? scene->next(group)
                                : recording.next(group);
    if (!more) {
      break;
    }
    // clear changes nothing; a resampled scene has its weather already
    if (spec.condition.kind != WeatherCondition::Kind::clear && !resampled) {
      for (std::size_t k = 0; k < group.firings.size(); ++k) {
        Rng rng(spec.seed, result->groups * group.firings.size() + k);
        weather.apply(group.firings[k], rng);
      }
    }
    if (calibrate) {
      for (Firing& f : group.firings) {
        spec.sensor.apply(f);
      }
    }
    if (!writer.add(group)) {
      *error = spec.output_path + ": write failed";
      return false;
    }
    if (result->groups == 0) {
      first_time = group.time_s;
    }
    last_time = group.time_s;
    ++result->groups;
    if (progress && (result->groups & 1023U) == 0U && expected_groups > 0.0) {
      progress(std::min(1.0, static_cast<double>(result->groups) / expected_groups));
    }
  }
  writer.finish();
  result->packets = writer.packets();
  result->simulated_seconds = last_time - first_time;
  if (result->packets == 0) {
    *error = spec.output_path + ": the input gave no complete packet";
    return false;
  }
  if (!pcap.commit(error)) {
    return false;
  }
  if (!write_labels(spec, result, error)) {
    std::remove(spec.output_path.c_str());
    return false;
  }
  return true;
}

}  // namespace lidarwx::sim
