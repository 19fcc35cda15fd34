// `alvinn bench`: runs a policy (a model file or the expert) through a benchmark suite
// (standard-v2 by default) headless in worker processes, shows progress, and writes the
// results file that `alvinn leaderboard` ranks (tools/leaderboard/results.h).

#include <stdlib.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "common/error.h"
#include "common/names.h"
#include "common/output_files.h"
#include "common/ranks.h"
#include "common/text_file.h"
#include "drive/drivers/model_policy.h"
#include "drive/suites/suite.h"
#include "drive/suites/suite_run.h"
#include "drive/suites/suite_score.h"
#include "tools/cli_options.h"
#include "tools/commands.h"
#include "tools/leaderboard/results.h"
#include "tools/scratch_dir.h"

namespace fs = std::filesystem;

namespace alvinn::tools {
namespace {

struct BenchArgs {
  std::string policy = "expert";
  std::string suite = "standard-v2";
  std::string name;
  std::string out;
  int workers = 2;
  bool quiet = false;
  bool list = false;
};

void list_suites() {
  for (const auto& s : drive::builtin_suites()) {
    std::printf("%-14s %s  %3d episodes  %s\n", s.full_name().c_str(), drive::suite_hash(s).c_str(),
                s.episode_count(), s.description.c_str());
  }
}

void run_bench(const BenchArgs& args) {
  if (args.list) {
    list_suites();
    return;
  }
  if (args.out.empty()) throw Error("--out", "a results file is required");
  const drive::Suite suite = drive::resolve_suite(args.suite);
  // The results file before any work: writable, and a results file when it exists.
  // Under MPI ranks only rank 0 writes it; the others run their share of the episodes.
  const bool writer = process_rank() == 0;
  const bool replacing = writer && claim_output_file(args.out, leaderboard::kResultsFileKind);

  leaderboard::EntryIdentity who;
  drive::SuiteRunOptions opt;
  opt.workers = args.workers;
  if (args.policy == "expert") {
    who.policy = "expert";
    who.name = args.name.empty() ? "expert" : args.name;
  } else {
    // Load once here so that a bad file fails before any episode (and its camera with it).
    drive::load_model_policy(args.policy);
    who.policy = "model";
    who.model_file = fs::path(args.policy).filename().string();
    // `leaderboard --verify` looks the model up by this name: it must be a plain one.
    check_plain_name(who.model_file, "the model file's name", args.policy);
    who.model_hash = leaderboard::file_hash(args.policy);
    who.name = args.name.empty() ? fs::path(args.policy).stem().string() : args.name;
    opt.driver = {args.policy, 0.0};
  }

  const auto episodes = drive::suite_episodes(suite);
  const auto t0 = std::chrono::steady_clock::now();
  opt.progress = [&](const drive::EpisodeOutcome& o, int done, int total) {
    if (args.quiet) return;
    const auto& c = suite.conditions[episodes[o.index].condition];
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double eta = done > 0 ? el / done * (total - done) : 0;
    if (o.ok) {
      const auto s = drive::score_episode(suite.scoring, o.result.metrics, c.length_m, true);
      std::fprintf(stderr,
                   "[%2d/%d %5.0fs, ~%4.0fs left] %-28s seed %-5llu DS %.3f  RC %.3f  %.2f km  "
                   "%d int  %d coll  %d dep  %d red  %d yield  %d miss  %.0f m off-road  %s%s\n",
                   done, total, el, eta, c.id.c_str(), static_cast<unsigned long long>(o.seed),
                   s.driving_score, s.route_completion, o.result.metrics.km(),
                   o.result.metrics.interventions, o.result.metrics.collisions,
                   o.result.metrics.lane_departures, o.result.metrics.red_lights,
                   o.result.metrics.yield_failures, o.result.metrics.missed_turns,
                   o.result.metrics.off_road_m, o.result.end_reason.c_str(),
                   o.attempts > 1 ? " (retried)" : "");
    } else {
      std::fprintf(stderr, "[%2d/%d %5.0fs] %-28s seed %-5llu FAILED: %s\n", done, total, el,
                   c.id.c_str(), static_cast<unsigned long long>(o.seed),
                   o.failures.empty() ? "" : o.failures.back().c_str());
    }
  };

  if (!args.quiet) {
    std::fprintf(stderr, "bench %s on %s (hash %s): %d episodes, %d worker(s)\n", who.name.c_str(),
                 suite.full_name().c_str(), drive::suite_hash(suite).c_str(), suite.episode_count(),
                 args.workers);
  }
  ScratchDir work("bench");  // the suite's networks
  const auto scenarios = drive::prepare_suite(suite, work.path());
  const auto outcomes = drive::run_suite(suite, scenarios, opt);
  std::string text =
      leaderboard::results_json(suite, who, outcomes, args.workers, leaderboard::utc_now());
  {
    // Where it ran, beside when: the unhashed "run" block gets the rank count (1 without
    // mpirun; `workers` there is per rank), which, like the timestamp, is no part of the
    // results: the file of `mpirun -np N` differs from the plain command's in these alone.
    auto j = nlohmann::json::parse(text);
    j["run"]["ranks"] = process_rank_count();
    text = j.dump(1) + "\n";
  }

  if (writer) write_file_atomically(args.out, text);

  std::vector<drive::ScoredEpisode> scored;
  bool all_ok = true;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const auto& c = suite.conditions[episodes[i].condition];
    drive::ScoredEpisode s;
    s.ok = outcomes[i].ok;
    s.length_m = c.length_m;
    all_ok = all_ok && s.ok;
    if (s.ok) s.metrics = outcomes[i].result.metrics;
    s.score = drive::score_episode(suite.scoring, s.metrics, c.length_m, s.ok);
    scored.push_back(s);
  }
  const auto a = drive::aggregate_scores(scored);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "%s on %s: Driving Score %.4f  route completion %.4f  penalty %.4f  %.2f km  "
      "%.2f interventions/km  autonomy %.2f%%  %d collisions  %d lane departures  %d red lights  "
      "%d failures to yield  %d missed turns  %d off-road (%.0f m)  %d stuck  mean |offset| "
      "%.3f m  first intervention %.0f m (KM mean to %.0f m, %d of %d episodes had one)  "
      "%d failed  (%.0f s wall, %d workers)\nwrote %s%s\n",
      who.name.c_str(), suite.full_name().c_str(), a.driving_score, a.route_completion, a.penalty,
      a.km, a.interventions_per_km, a.autonomy_pct, a.collisions, a.lane_departures, a.red_lights,
      a.yield_failures, a.missed_turns, a.off_road, a.off_road_m, a.stuck_episodes,
      a.mean_abs_offset_m, a.first_intervention_m, a.first_intervention_horizon_m,
      a.first_intervention_events, a.episodes - a.failed_episodes, a.failed_episodes, wall,
      args.workers, args.out.c_str(),
      replacing ? " (replaced the results file that was there)" : "");
  if (!all_ok) exit_code() = 1;
}

}  // namespace

void register_bench(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Run a policy through a versioned benchmark suite and write a results file");
  add_policy_option(cmd, args->policy);
  add_suite_option(cmd, args->suite, "Built-in suite (see --list) or a suite JSON file");
  cmd->add_option("--name", args->name, "Entry name on the leaderboard (default: file stem)");
  add_out_option(cmd, args->out, "Results file to write (RESULTS.json)", false);
  add_workers_option(cmd, args->workers);
  add_quiet_flag(cmd, args->quiet, "No progress lines");
  cmd->add_flag("--list", args->list, "List the built-in suites with their hashes and exit");
  cmd->callback([args]() { run_bench(*args); });
}

}  // namespace alvinn::tools
