// `alvinn leaderboard`: checks benchmark results files (suite version and hash, results
// hash, every metric's range, scores re-derived from the episodes), ranks the accepted ones
// by Driving Score and writes DIR/leaderboard.md and the self-contained DIR/index.html.
// Rejected files are listed with their reasons on both pages and on stderr, and make the
// exit status 1. With --verify, every accepted entry's suite is run again with its policy
// (a model found by its file's hash) and its metrics compared bit for bit.

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/output_files.h"
#include "common/problems.h"
#include "common/text_file.h"
#include "drive/episodes/stats.h"
#include "drive/suites/suite.h"
#include "drive/suites/suite_run.h"
#include "tools/cli_options.h"
#include "tools/commands.h"
#include "tools/leaderboard/board.h"
#include "tools/leaderboard/results.h"
#include "tools/scratch_dir.h"

namespace fs = std::filesystem;

namespace alvinn::tools {
namespace {

struct LeaderboardArgs {
  std::vector<std::string> files;
  std::string suite = "standard-v2";
  std::string out;
  bool verify = false;
  std::vector<std::string>
      models;  // where --verify looks for model files, after the results' folder
  int workers = 2;
};

// The model file of a model entry: its file name in the results file's folder, then in
// each --models folder, the first whose bytes have the entry's hash. "" with `looked` saying
// where it looked when there is none.
std::string find_model(const leaderboard::Entry& e, const std::vector<std::string>& folders,
                       std::string& looked) {
  std::vector<fs::path> places = {fs::path(e.file).parent_path()};
  for (const auto& f : folders) places.push_back(f);
  for (const auto& place : places) {
    const fs::path candidate = (place.empty() ? fs::path(".") : place) / e.who.model_file;
    looked += (looked.empty() ? "" : ", ") + candidate.string();
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && leaderboard::file_hash(candidate) == e.who.model_hash)
      return candidate.string();
  }
  return "";
}

// The first raw metrics that differ between `file` and `rerun`, as "distance_m 150.2 vs 150.7".
std::string first_difference(const drive::EpisodeMetrics& file,
                             const drive::EpisodeMetrics& rerun) {
  const nlohmann::json a = drive::metrics_to_json(file), b = drive::metrics_to_json(rerun);
  std::string out;
  for (const auto& [key, value] : a.items()) {
    if (b.contains(key) && b[key] != value)
      out +=
          (out.empty() ? "" : ", ") + key + " " + value.dump() + " in the file vs " + b[key].dump();
  }
  return out.empty() ? "the same rounded values, other bits" : out;
}

// Runs the suite again for every accepted entry and compares (the leaderboard's --verify).
// Returns false when any entry could not be verified or differs.
bool verify_entries(std::vector<leaderboard::Entry>& entries, const drive::Suite& suite,
                    const LeaderboardArgs& args) {
  ScratchDir work("verify");  // the suite's networks, built once for every entry
  const auto scenarios = drive::prepare_suite(suite, work.path());
  const auto episodes = drive::suite_episodes(suite);
  bool all = true;
  for (auto& e : entries) {
    if (!e.accepted()) continue;
    drive::SuiteRunOptions opt;
    opt.workers = args.workers;
    std::string how = "the expert";
    if (e.who.policy == "model") {
      std::string looked;
      const std::string model = find_model(e, args.models, looked);
      if (model.empty()) {
        e.verification = "not verified: needs the model file " + e.who.model_file + " (hash " +
                         e.who.model_hash + "); looked for it at " + looked +
                         " (more folders with --models DIR)";
        std::printf("%s: %s\n", e.who.name.c_str(), e.verification.c_str());
        all = false;
        continue;
      }
      opt.driver = {model, 0.0};
      how = model;
    }
    std::fprintf(stderr, "verifying %s: running %s with %s (%d episodes)\n", e.who.name.c_str(),
                 suite.full_name().c_str(), how.c_str(), suite.episode_count());
    const auto outcomes = drive::run_suite(suite, scenarios, opt);
    std::size_t same = 0;
    std::string differs;
    for (std::size_t i = 0; i < outcomes.size(); ++i) {
      const auto& want = e.episodes[i];
      const bool match =
          outcomes[i].ok == want.ok &&
          (!want.ok || drive::same_metrics(want.metrics, outcomes[i].result.metrics));
      if (match) {
        ++same;
      } else if (differs.empty()) {
        const auto& c = suite.conditions[static_cast<std::size_t>(episodes[i].condition)];
        differs =
            "episode " + std::to_string(i) + " (" + c.id + ", seed " +
            std::to_string(episodes[i].seed) + ") differs: " +
            (outcomes[i].ok && want.ok
                 ? first_difference(want.metrics, outcomes[i].result.metrics)
                 : std::string(want.ok ? "it failed when run again" : "it failed in the file"));
      }
    }
    const std::string count = std::to_string(same) + "/" + std::to_string(outcomes.size());
    if (same == outcomes.size()) {
      e.verification =
          "verified: " + count + " episodes match bit for bit (re-run with " + how + ")";
    } else {
      e.verification = "NOT verified: " + count + " episodes match bit for bit; " + differs;
      all = false;
    }
    std::printf("%s: %s\n", e.who.name.c_str(), e.verification.c_str());
  }
  return all;
}

void run_leaderboard(const LeaderboardArgs& args) {
  if (args.files.empty()) throw Error("leaderboard", "no results files given");
  if (args.out.empty()) throw Error("--out", "an output folder is required");
  const drive::Suite suite = drive::resolve_suite(args.suite);
  // Outputs before any work: a writable folder, and the pages replace only pages of ours.
  const fs::path md = fs::path(args.out) / "leaderboard.md";
  const fs::path html = fs::path(args.out) / "index.html";
  claim_output_file(md, leaderboard::kLeaderboardMarkdownKind);
  claim_output_file(html, leaderboard::kLeaderboardHtmlKind);
  std::vector<leaderboard::Entry> entries;
  for (const auto& f : args.files) entries.push_back(leaderboard::read_results(f, suite));
  const bool verified = !args.verify || verify_entries(entries, suite, args);
  const leaderboard::Leaderboard board = leaderboard::build_leaderboard(suite, std::move(entries));

  write_file_atomically(md, leaderboard::leaderboard_markdown(board));
  write_file_atomically(html, leaderboard::leaderboard_html(board));

  std::printf("%s (hash %s): %zu ranked, %zu rejected\n", suite.full_name().c_str(),
              board.suite_hash.c_str(), board.ranked.size(), board.rejected.size());
  for (std::size_t i = 0; i < board.ranked.size(); ++i) {
    const auto& e = board.ranked[i];
    std::printf("%3zu. %-24s DS %.4f  %.2f int/km  %d coll\n", i + 1, e.who.name.c_str(),
                e.total.driving_score, e.total.interventions_per_km, e.total.collisions);
  }
  for (const auto& e : board.rejected) {
    Problems why;
    why.add_all(e.problems);
    std::fprintf(stderr, "alvinn: REJECTED %s: %s\n", e.file.c_str(), why.message().c_str());
  }
  std::printf("wrote %s and %s\n", md.c_str(), html.c_str());
  if (!board.rejected.empty() || !verified) exit_code() = 1;
}

}  // namespace

void register_leaderboard(CLI::App& app) {
  auto args = std::make_shared<LeaderboardArgs>();
  CLI::App* cmd = app.add_subcommand(
      "leaderboard", "Rank benchmark results files into Markdown and a self-contained HTML page");
  cmd->add_option("files", args->files, "Results files written by `alvinn bench`")->required();
  add_suite_option(cmd, args->suite, "The suite this leaderboard is for (name or JSON file)");
  add_out_option(cmd, args->out, "Output folder (leaderboard.md, index.html)", true);
  cmd->add_flag("--verify", args->verify,
                "Run every accepted entry's suite again with its policy (a model found by its "
                "hash, next to its results file or in --models) and check that the metrics "
                "match bit for bit");
  cmd->add_option("--models", args->models,
                  "With --verify: more folders to look for model files in");
  add_workers_option(cmd, args->workers);
  cmd->callback([args]() { run_leaderboard(*args); });
}

}  // namespace alvinn::tools
