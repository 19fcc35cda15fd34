// `alvinn dagger`: the DAgger experiment end to end in a run folder (drive/dagger/dagger.h), with
// progress throughout, the report (Markdown + PNG plots) and a final table. With no
// arguments it runs the built-in default experiment into runs/dagger-YYYYMMDD-sSEED.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>

#include "common/error.h"
#include "common/ranks.h"
#include "drive/dagger/dagger.h"
#include "drive/dagger/dagger_config.h"
#include "tools/cli_options.h"
#include "tools/commands.h"
#include "tools/mpi/rank_folders.h"
#include "tools/report/dagger_report.h"

namespace fs = std::filesystem;

namespace alvinn::tools {
namespace {

struct DaggerArgs {
  std::string config;
  std::string out;
  std::string resume;
  bool print_config = false;
  bool force = false;
};

std::string default_run_dir(std::uint64_t seed) {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[64];
  std::snprintf(b, sizeof b, "runs/dagger-%04d%02d%02d-s%llu", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, static_cast<unsigned long long>(seed));
  return b;
}

void run(const DaggerArgs& a) {
  if (a.print_config) {
    const drive::DaggerConfig c =
        a.config.empty() ? drive::DaggerConfig{} : drive::load_dagger_config(a.config);
    std::printf("%s", drive::dagger_config_to_toml(c, /*with_help=*/true).c_str());
    return;
  }
  if (!a.resume.empty() && (!a.out.empty() || !a.config.empty())) {
    throw Error(
        "alvinn dagger",
        "--resume RUN takes the config from RUN/config.toml: give no --out or --config with it");
  }
  const auto t0 = std::chrono::steady_clock::now();
  fs::path dir;
  drive::DaggerConfig c;
  // Under MPI ranks rank 0 writes the run folder, the others a replica of it
  // (tools/mpi/rank_folders.h); `dir` is this rank's.
  if (!a.resume.empty()) {
    dir = a.resume;
    sync_folder_from_rank0(a.resume, rank_local_path(a.resume));
    const drive::RunFolder run(rank_local_path(a.resume));
    if (!fs::exists(run.config())) throw Error(a.resume, "not a run folder (no config.toml)");
    c = drive::load_dagger_config(run.config().string());
    std::fprintf(stderr, "resuming %s\n", dir.string().c_str());
  } else {
    if (!a.config.empty()) c = drive::load_dagger_config(a.config);
    dir = a.out.empty() ? fs::path(default_run_dir(c.seed)) : fs::path(a.out);
    // One name on every rank (the default one has the date in it).
    if (Ranks* r = process_ranks()) dir = r->broadcast(dir.string());
    if (!a.config.empty()) {
      // A new run replaces its folder whole (--force): never the one the user's own
      // experiment file lives in.
      const auto real = [](const fs::path& p) {
        fs::path r = fs::weakly_canonical(p);
        return r.has_filename() ? r : r.parent_path();  // "exp/" is exp
      };
      const fs::path cfg = real(a.config), out = real(dir);
      const auto [o, c_it] = std::mismatch(out.begin(), out.end(), cfg.begin(), cfg.end());
      if (o == out.end())
        throw Error(a.config, "lies inside --out " + dir.string() +
                                  ", which a new run would take over; choose another --out");
    }
    drive::RunFolder(rank_local_path(dir.string())).create(c, a.force);
    std::fprintf(stderr, "DAgger run in %s (%s)\n", dir.string().c_str(),
                 a.config.empty() ? "the default experiment" : a.config.c_str());
  }
  const fs::path shown = dir;  // rank 0's folder, in messages
  dir = rank_local_path(dir.string());
  drive::DaggerSummary s = drive::run_dagger(c, dir);
  if (process_rank() == 0) write_dagger_report(dir, c, s);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("\nDAgger: %zu iteration(s), best on validation: iteration %d (%s)\n",
              s.iterations.size(), s.best_iteration, s.iterations.back().stop_reason.c_str());
  std::printf("%s", dagger_results_table(s).c_str());
  std::printf("\nwhere the interventions happened:\n%s", dagger_places_table(s).c_str());
  std::printf("run folder: %s (report.md, dagger_*.png); this invocation took %.0f s\n",
              shown.string().c_str(), secs);
}

}  // namespace

void register_dagger(CLI::App& app) {
  auto a = std::make_shared<DaggerArgs>();
  CLI::App* cmd = app.add_subcommand("dagger",
                                     "Run a DAgger experiment (default: the built-in one, ~10 min) "
                                     "with BC baselines and a report");
  cmd->add_option("--config", a->config, "Experiment TOML (see --print-config for every key)");
  cmd->add_option("--out", a->out, "Run folder to create (default runs/dagger-YYYYMMDD-sSEED)");
  cmd->add_option("--resume", a->resume,
                  "Continue an interrupted run folder (or reprint a finished one)");
  add_force_flag(cmd, a->force, "Replace an earlier run in --out (whole) instead of refusing");
  cmd->add_flag("--print-config", a->print_config,
                "Print the (default or given) config as TOML, each key with its help, and exit");
  cmd->callback([a] { run(*a); });
}

}  // namespace alvinn::tools
