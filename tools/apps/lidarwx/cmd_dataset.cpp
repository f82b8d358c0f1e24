// lidarwx dataset build SPEC --out DIR: a whole labelled dataset from a committed spec.
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "lidarwx/sim/dataset.hpp"

namespace lidarwx::cli {

Command add_dataset_command(CLI::App& app) {
  struct Args {
    std::string spec;
    std::string out;
  };
  auto a = std::make_shared<Args>();
  CLI::App* dataset = app.add_subcommand("dataset", "Labelled datasets from a spec file");
  dataset->require_subcommand(1);
  CLI::App* build = dataset->add_subcommand(
      "build", "Simulate every source x condition x return mode of SPEC into DIR "
               "(DIR/<mode>/frames.csv holds the features and labels of every frame)");
  build->add_option("SPEC", a->spec,
                    "Dataset spec (TOML), e.g. tools/data/datasets/weather_v1.toml")
      ->required();
  build->add_option("--out", a->out, "Output folder")->required();
  return [a, build]() {
    if (!build->parsed()) {
      return 2;
    }
    sim::DatasetSpec spec;
    std::string error;
    if (!sim::load_dataset_spec(a->spec, &spec, &error)) {
      std::fprintf(stderr, "lidarwx dataset build: %s\n", error.c_str());
      return 1;
    }
    const bool tty = isatty(STDERR_FILENO) != 0;
    auto progress = [tty](std::size_t done, std::size_t total) {
      if (tty) {
        const int bar = static_cast<int>(40.0 * static_cast<double>(done) / static_cast<double>(total));
        std::fprintf(stderr, "\r[%-40.*s] %zu/%zu simulations", bar,
                     "########################################", done, total);
      }
    };
    const bool ok = sim::build_dataset(spec, a->out, &error, progress);
    if (tty) {
      std::fprintf(stderr, "\n");
    }
    if (!ok) {
      std::fprintf(stderr, "lidarwx dataset build: %s\n", error.c_str());
      return 1;
    }
    std::fprintf(stderr, "dataset %s: %zu sources x %zu conditions x %zu modes in %s\n",
                 spec.name.c_str(), spec.sources.size(), spec.conditions.size(),
                 spec.modes.size(), a->out.c_str());
    return 0;
  };
}

}  // namespace lidarwx::cli
