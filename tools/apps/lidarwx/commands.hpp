// Subcommands of the lidarwx tool. Each registers itself on the app and returns the
// callback that runs it (exit code: 0 ok, 1 failure).
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace lidarwx::cli {

using Command = std::function<int()>;

Command add_decode_command(CLI::App& app);
Command add_features_command(CLI::App& app);
Command add_simulate_command(CLI::App& app);
Command add_dataset_command(CLI::App& app);
Command add_train_command(CLI::App& app);
Command add_eval_command(CLI::App& app);
Command add_classify_command(CLI::App& app);
Command add_model_header_command(CLI::App& app);
Command add_replay_command(CLI::App& app);
Command add_convert_command(CLI::App& app);

}  // namespace lidarwx::cli
