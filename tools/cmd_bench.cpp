// `alvinn bench`: runs a policy (a model file or the expert) through a benchmark suite
// (standard-v1 by default) headless in worker processes, shows progress, and writes the
// results file that `alvinn leaderboard` ranks (tools/leaderboard/results.h).

#include <stdlib.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "common/error.h"
#include "drive/drivers/expert.h"
#include "drive/camera/model_camera.h"
#include "drive/drivers/net_policy.h"
#include "drive/suites/suite.h"
#include "drive/suites/suite_run.h"
#include "drive/suites/suite_score.h"
#include "nets/model_file.h"
#include "tools/commands.h"
#include "tools/leaderboard/results.h"

namespace fs = std::filesystem;

namespace alvinn::tools {
namespace {

struct BenchArgs {
  std::string policy = "expert";
  std::string suite = "standard-v1";
  std::string name;
  std::string out;
  int workers = 2;
  bool quiet = false;
  bool list = false;
};

// A scratch folder for the suite's networks, removed when the run ends.
class ScratchDir {
 public:
  ScratchDir() {
    std::string tmpl = (fs::temp_directory_path() / "alvinn-bench-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw Error(tmpl, "cannot create a temporary folder");
    path_ = tmpl;
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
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
  if (args.workers < 1) throw Error("--workers", "must be at least 1");
  const drive::Suite suite = drive::resolve_suite(args.suite);

  leaderboard::EntryIdentity who;
  drive::SuiteRunOptions opt;
  opt.workers = args.workers;
  if (args.policy == "expert") {
    who.policy = "expert";
    who.name = args.name.empty() ? "expert" : args.name;
    opt.make_policy = [] { return std::make_unique<drive::Expert>(); };
  } else {
    // Load once here so that a bad file fails before any episode, and to fit the camera.
    const nets::Model model = nets::load_model(args.policy);
    who.policy = "model";
    who.model_file = fs::path(args.policy).filename().string();
    who.model_hash = leaderboard::file_hash(args.policy);
    who.name = args.name.empty() ? fs::path(args.policy).stem().string() : args.name;
    opt.needs_camera = true;
    opt.camera = drive::camera_for_model(model, args.policy);
    const std::string file = args.policy;
    opt.make_policy = [file] { return std::make_unique<drive::NetPolicy>(file); };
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
                   "[%2d/%d %5.0fs, ~%4.0fs left] %-28s seed %-5llu DS %.3f  %.2f km  %d int  "
                   "%d coll  %d dep%s\n",
                   done, total, el, eta, c.id.c_str(), static_cast<unsigned long long>(o.seed),
                   s.driving_score, o.result.metrics.km(), o.result.metrics.interventions,
                   o.result.metrics.collisions, o.result.metrics.lane_departures,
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
  ScratchDir work;
  const auto scenarios = drive::prepare_suite(suite, work.path());
  const auto outcomes = drive::run_suite(suite, scenarios, opt);
  const std::string text =
      leaderboard::results_json(suite, who, outcomes, args.workers, leaderboard::utc_now());

  const fs::path out(args.out);
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  drive::write_file_atomically(args.out, text);

  std::vector<drive::ScoredEpisode> scored;
  bool all_ok = true;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const auto& c = suite.conditions[episodes[i].condition];
    drive::ScoredEpisode s;
    s.ok = outcomes[i].ok;
    all_ok = all_ok && s.ok;
    if (s.ok) s.metrics = outcomes[i].result.metrics;
    s.score = drive::score_episode(suite.scoring, s.metrics, c.length_m, s.ok);
    scored.push_back(s);
  }
  const auto a = drive::aggregate_scores(scored);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "%s on %s: Driving Score %.4f  route completion %.4f  penalty %.4f  %.2f km  "
      "%.2f interventions/km  autonomy %.2f%%  %d collisions  %d lane departures  mean |offset| "
      "%.3f m  %d failed  (%.0f s wall, %d workers)\nwrote %s\n",
      who.name.c_str(), suite.full_name().c_str(), a.driving_score, a.route_completion, a.penalty,
      a.km, a.interventions_per_km, a.autonomy_pct, a.collisions, a.lane_departures,
      a.mean_abs_offset_m, a.failed_episodes, wall, args.workers, args.out.c_str());
  if (!all_ok) exit_code() = 1;
}

}  // namespace

void register_bench(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Run a policy through a versioned benchmark suite and write a results file");
  cmd->add_option("--policy", args->policy, "'expert' or a model file (.alv)")
      ->capture_default_str();
  cmd->add_option("--suite", args->suite, "Built-in suite (see --list) or a suite JSON file")
      ->capture_default_str();
  cmd->add_option("--name", args->name, "Entry name on the leaderboard (default: file stem)");
  cmd->add_option("--out", args->out, "Results file to write (RESULTS.json)");
  cmd->add_option("--workers", args->workers, "Worker processes running episodes in parallel")
      ->capture_default_str();
  cmd->add_flag("--quiet", args->quiet, "No progress lines");
  cmd->add_flag("--list", args->list, "List the built-in suites with their hashes and exit");
  cmd->callback([args]() { run_bench(*args); });
}

}  // namespace alvinn::tools
