// lidarwx: host command-line tool over the device library.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <map>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"lidarwx: lidar weather features from VLP-16 recordings"};
  app.require_subcommand(1);
  std::map<const CLI::App*, lidarwx::cli::Command> commands;
  auto decode = lidarwx::cli::add_decode_command(app);
  commands[app.get_subcommand("decode")] = decode;
  auto features = lidarwx::cli::add_features_command(app);
  commands[app.get_subcommand("features")] = features;
  auto simulate = lidarwx::cli::add_simulate_command(app);
  commands[app.get_subcommand("simulate")] = simulate;
  auto dataset = lidarwx::cli::add_dataset_command(app);
  commands[app.get_subcommand("dataset")] = dataset;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  for (const auto& [sub, run] : commands) {
    if (sub->parsed()) {
      return run();
    }
  }
  return 2;
}
