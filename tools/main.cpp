// alvinn: teach a car to drive from 30x32 camera images (ALVINN, 1989) with behaviour
// cloning and DAgger, inside SUMO traffic. One try/catch for the whole program.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>

#include "common/error.h"
#include "nets/isa.h"
#include "tools/commands.h"

int main(int argc, char** argv) {
  CLI::App app{
      "alvinn: learn to steer from a 30x32 camera image (ALVINN) in SUMO traffic, with "
      "behaviour cloning and DAgger"};
  // "alvinn 0.1.0 (kernels: avx512; available: avx512 avx2 eigen)": which kernel backend
  // this process uses (nets/isa.h; a bad ALVINN_ISA is reported as an error).
  app.set_version_flag("--version", [] {
    return std::string("alvinn ") + ALVINN_VERSION + " (" + alvinn::nets::kernels_summary() + ")";
  });
  app.require_subcommand(1);
  app.fallthrough(false);
  // In the order of the workflow: tracks, driving, camera, data, learning, outputs.
  alvinn::tools::register_scenarios(app);
  alvinn::tools::register_drive(app);
  alvinn::tools::register_net(app);
  alvinn::tools::register_render(app);
  alvinn::tools::register_collect(app);
  alvinn::tools::register_train(app);
  alvinn::tools::register_dagger(app);
  alvinn::tools::register_video(app);
  alvinn::tools::register_export(app);
  alvinn::tools::register_dataset(app);
  alvinn::tools::register_bench(app);
  alvinn::tools::register_leaderboard(app);

  try {
    // A bad ALVINN_ISA stops every command here, before any work, with its message.
    alvinn::nets::active_isa();
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const alvinn::Error& e) {
    std::fprintf(stderr, "alvinn: error: %s\n", e.what());
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    // The environment's refusal (a folder that cannot be made, a full disk), not a bug:
    // said like any other error about a file. Commands check their outputs first, so this is
    // the safety net, not the way.
    std::fprintf(stderr, "alvinn: error: %s: %s\n",
                 e.path1().empty() ? "file system" : e.path1().c_str(), e.code().message().c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "alvinn: unexpected error: %s\n", e.what());
    return 2;
  }
  return alvinn::tools::exit_code();
}
