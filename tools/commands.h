#pragma once
// Each subcommand lives in tools/cmd_<name>.cpp and registers itself on the root app.
// A subcommand's callback throws alvinn::Error on bad input; main turns that into a
// message and a non-zero exit.

#include <CLI/CLI.hpp>

namespace alvinn::tools {

// Exit code a subcommand sets when it ran but the result is a failure (e.g. a benchmark
// whose suite hash does not match). Bad input throws instead.
inline int& exit_code() {
  static int code = 0;
  return code;
}

// `alvinn drive` and `alvinn scenarios` (tools/cmd_drive.cpp, tools/cmd_scenarios.cpp).
void register_drive(CLI::App& app);
void register_scenarios(CLI::App& app);
// `alvinn train` (tools/cmd_train.cpp).
void register_train(CLI::App& app);
// `alvinn net` (tools/cmd_net.cpp).
void register_net(CLI::App& app);
// `alvinn render` (tools/cmd_render.cpp).
void register_render(CLI::App& app);
// `alvinn video` (tools/cmd_video.cpp).
void register_video(CLI::App& app);
// `alvinn dataset export` (tools/cmd_dataset.cpp).
void register_dataset(CLI::App& app);

// `alvinn bench` and `alvinn leaderboard` (tools/cmd_bench.cpp, tools/cmd_leaderboard.cpp).
void register_bench(CLI::App& app);
void register_leaderboard(CLI::App& app);
// `alvinn collect` and `alvinn dagger` (tools/cmd_collect.cpp, tools/cmd_dagger.cpp).
void register_collect(CLI::App& app);
void register_dagger(CLI::App& app);
// `alvinn export` (tools/cmd_export.cpp).
void register_export(CLI::App& app);

}  // namespace alvinn::tools
