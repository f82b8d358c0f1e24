// lidarwx simulate (--in FILE | --scene TYPE --frames N) (--clear | --fog MOR | --rain RATE)
//                  [--return-mode dual|strongest|last] [--seed S] --out FILE.pcap
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "lidarwx/sim/scene.hpp"
#include "lidarwx/sim/simulation.hpp"

namespace lidarwx::cli {

namespace {
struct SimulateArgs {
  std::string in;
  std::string scene;
  unsigned frames = 0;
  double rpm = 600.0;
  bool clear = false;
  double fog = -1.0;
  double rain = -1.0;
  std::string return_mode = "dual";
  unsigned long long seed = 1;
  std::string out;
  unsigned port = 2368;
};

vlp16::ReturnMode parse_mode(const std::string& m) {
  return m == "strongest" ? vlp16::ReturnMode::strongest
         : m == "last"    ? vlp16::ReturnMode::last
                          : vlp16::ReturnMode::dual;
}
}  // namespace

Command add_simulate_command(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "Add simulated fog or rain to a recording or a generated road scene "
                  "(docs/simulation.md); writes a pcap and FILE.labels.csv");
  auto* in = sub->add_option("--in", a->in, "Recording: pcap, pcapng or raw 1206-byte payloads");
  auto* scene = sub->add_option("--scene", a->scene, "Generated scene: " + sim::scenario_names());
  sub->add_option("--frames", a->frames, "Revolutions of the generated scene")->needs(scene);
  sub->add_option("--rpm", a->rpm, "Spin rate of the generated scene, 300..1200 (600 = 10 Hz)")
      ->needs(scene)
      ->capture_default_str();
  in->excludes(scene);
  auto* clear = sub->add_flag("--clear", a->clear, "No weather");
  auto* fog = sub->add_option("--fog", a->fog, "Fog with this meteorological optical range, m");
  auto* rain = sub->add_option("--rain", a->rain, "Rain at this rate, mm/h");
  clear->excludes(fog)->excludes(rain);
  fog->excludes(rain);
  sub->add_option("--return-mode", a->return_mode, "Output return mode")
      ->check(CLI::IsMember({"dual", "strongest", "last"}))
      ->capture_default_str();
  sub->add_option("--seed", a->seed, "Random seed (same inputs and seed: same bytes)")
      ->capture_default_str();
  sub->add_option("--port", a->port, "UDP port of the input's data packets")->capture_default_str();
  sub->add_option("--out", a->out, "Output pcap")->required();
  return [a, in, scene, clear, fog, rain]() {
    if (in->count() == 0 && scene->count() == 0) {
      std::fprintf(stderr, "lidarwx simulate: give --in FILE or --scene TYPE --frames N\n");
      return 1;
    }
    if (clear->count() == 0 && fog->count() == 0 && rain->count() == 0) {
      std::fprintf(stderr, "lidarwx simulate: give --clear, --fog MOR or --rain RATE\n");
      return 1;
    }
    sim::SimulationSpec spec;
    spec.input_path = a->in;
    spec.scene = a->scene;
    spec.frames = a->frames;
    spec.rpm = a->rpm;
    spec.condition = fog->count() > 0    ? sim::WeatherCondition::fog(a->fog)
                     : rain->count() > 0 ? sim::WeatherCondition::rain(a->rain)
                                         : sim::WeatherCondition::clear();
    spec.output_mode = parse_mode(a->return_mode);
    spec.seed = a->seed;
    spec.output_path = a->out;
    spec.capture.data_port = static_cast<std::uint16_t>(a->port);
    spec.compute_features = false;  // the labels need frame cuts only
    const bool tty = isatty(STDERR_FILENO) != 0;
    auto progress = [tty](double f) {
      if (tty) {
        const int done = static_cast<int>(f * 40.0);
        std::fprintf(stderr, "\r[%-40.*s] %3d%%", done, "########################################",
                     static_cast<int>(f * 100.0));
      }
    };
    const auto start = std::chrono::steady_clock::now();
    sim::SimulationResult result;
    std::string error;
    const bool ok = sim::simulate(spec, &result, &error, progress);
    if (tty) {
      std::fprintf(stderr, "\r%60s\r", "");
    }
    if (!ok) {
      std::fprintf(stderr, "lidarwx simulate: %s\n", error.c_str());
      return 1;
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr,
                 "%s: %llu packets, %u frames (%u complete), %.2f s of sensor time in %.2f s "
                 "(%.0fx real time); labels in %s\n",
                 spec.output_path.c_str(), static_cast<unsigned long long>(result.packets),
                 result.frames, result.complete_frames, result.simulated_seconds, wall,
                 wall > 0.0 ? result.simulated_seconds / wall : 0.0,
                 sim::labels_path(spec.output_path).c_str());
    return 0;
  };
}

}  // namespace lidarwx::cli
