// lidarwx: host command-line tool over the device library.
#include <CLI/CLI.hpp>

#include <utility>
#include <vector>

#include "commands.hpp"

int main(int argc, char** argv) {
  using lidarwx::cli::Command;
  CLI::App app{"lidarwx: decode VLP-16 recordings, compute their weather features, simulate weather, convert other sensors' point clouds, train, evaluate and run the weather model, replay recordings over UDP"};
  app.require_subcommand(1);
  const std::pair<const char*, Command (*)(CLI::App&)> subcommands[] = {
      {"decode", lidarwx::cli::add_decode_command},
      {"features", lidarwx::cli::add_features_command},
      {"simulate", lidarwx::cli::add_simulate_command},
      {"dataset", lidarwx::cli::add_dataset_command},
      {"classify", lidarwx::cli::add_classify_command},
      {"model-header", lidarwx::cli::add_model_header_command},
      {"replay", lidarwx::cli::add_replay_command},
      {"convert", lidarwx::cli::add_convert_command},
#ifdef LIDARWX_HAVE_TRAINER
      {"train", lidarwx::cli::add_train_command},
      {"eval", lidarwx::cli::add_eval_command},
#endif
  };
  std::vector<std::pair<const CLI::App*, Command>> commands;
  for (const auto& [name, add] : subcommands) {
    Command run = add(app);
    commands.emplace_back(app.get_subcommand(name), std::move(run));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  for (const auto& [sub, run] : commands) {
    if (sub->parsed()) {
      return run();
    }
  }
  return 2;
}
