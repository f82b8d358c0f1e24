// Simulation speed: sensor time simulated per wall-clock second on one core, for a
// recording and a generated scene, each into a dual-return stream (the goal: >= 50x).
// Usage: lidarwx_bench_simulation [RECORDING]   (default: tests/data/einride_strongest_400pkts.bin)
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "lidarwx/sim/simulation.hpp"

namespace {

using lidarwx::sim::SimulationResult;
using lidarwx::sim::SimulationSpec;
using lidarwx::sim::WeatherCondition;

double run(const SimulationSpec& spec, SimulationResult* result) {
  std::string error;
  double best = 1e9;
  for (int rep = 0; rep < 3; ++rep) {  // best of three: the machine is shared
    const auto t0 = std::chrono::steady_clock::now();
    if (!lidarwx::sim::simulate(spec, result, &error)) {
      std::fprintf(stderr, "bench_simulation: %s\n", error.c_str());
      std::exit(1);
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = s < best ? s : best;
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string recording =
      argc > 1 ? argv[1] : std::string(LIDARWX_SOURCE_DIR) + "/tests/data/einride_strongest_400pkts.bin";
  const std::string out = (std::filesystem::temp_directory_path() / "lidarwx_bench_sim.pcap").string();
  struct Case {
    const char* name;
    bool scene;
    WeatherCondition condition;
  };
  const Case cases[] = {
      {"recording, clear", false, WeatherCondition::clear()},
      {"recording, fog MOR 40 m", false, WeatherCondition::fog(40.0)},
      {"recording, rain 30 mm/h", false, WeatherCondition::rain(30.0)},
      {"scene traffic_jam, clear", true, WeatherCondition::clear()},
      {"scene traffic_jam, fog MOR 40 m", true, WeatherCondition::fog(40.0)},
      {"scene traffic_jam, rain 30 mm/h", true, WeatherCondition::rain(30.0)},
  };
  std::printf("%-34s %10s %10s %10s %12s\n", "case (dual-return output)", "sensor s", "wall s",
              "x realtime", "packets");
  for (const Case& c : cases) {
    SimulationSpec spec;
    if (c.scene) {
      spec.scene = "traffic_jam";
      spec.frames = 20;
    } else {
      spec.input_path = recording;
    }
    spec.condition = c.condition;
    spec.output_path = out;
    spec.compute_features = false;  // as `lidarwx simulate` runs
    SimulationResult r;
    const double wall = run(spec, &r);
    std::printf("%-34s %10.2f %10.3f %10.1f %12llu\n", c.name, r.simulated_seconds, wall,
                r.simulated_seconds / wall, static_cast<unsigned long long>(r.packets));
  }
  std::filesystem::remove(out);
  std::filesystem::remove(lidarwx::sim::labels_path(out));
  std::printf("(one thread, as `lidarwx simulate` runs: input, weather, pcap, and a decode"
              " of the output to cut the frames for the labels)\n");
  return 0;
}
