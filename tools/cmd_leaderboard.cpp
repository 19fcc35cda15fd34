// `alvinn leaderboard`: checks benchmark results files (suite version and hash, results
// hash, scores re-derived from the episodes), ranks the accepted ones by Driving Score and
// writes DIR/leaderboard.md and the self-contained DIR/index.html. Rejected files are listed
// with their reasons on both pages and on stderr, and make the exit status 1.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/problems.h"
#include "common/text_file.h"
#include "drive/episodes/stats.h"
#include "drive/suites/suite.h"
#include "tools/cli_options.h"
#include "tools/commands.h"
#include "tools/leaderboard/board.h"
#include "tools/leaderboard/results.h"

namespace fs = std::filesystem;

namespace alvinn::tools {
namespace {

struct LeaderboardArgs {
  std::vector<std::string> files;
  std::string suite = "standard-v1";
  std::string out;
};

void run_leaderboard(const LeaderboardArgs& args) {
  if (args.files.empty()) throw Error("leaderboard", "no results files given");
  if (args.out.empty()) throw Error("--out", "an output folder is required");
  const drive::Suite suite = drive::resolve_suite(args.suite);
  std::vector<leaderboard::Entry> entries;
  for (const auto& f : args.files) entries.push_back(leaderboard::read_results(f, suite));
  const leaderboard::Leaderboard board = leaderboard::build_leaderboard(suite, std::move(entries));

  fs::create_directories(args.out);
  write_file_atomically(fs::path(args.out) / "leaderboard.md",
                               leaderboard::leaderboard_markdown(board));
  write_file_atomically(fs::path(args.out) / "index.html",
                               leaderboard::leaderboard_html(board));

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
  std::printf("wrote %s/leaderboard.md and %s/index.html\n", args.out.c_str(), args.out.c_str());
  if (!board.rejected.empty()) exit_code() = 1;
}

}  // namespace

void register_leaderboard(CLI::App& app) {
  auto args = std::make_shared<LeaderboardArgs>();
  CLI::App* cmd = app.add_subcommand(
      "leaderboard", "Rank benchmark results files into Markdown and a self-contained HTML page");
  cmd->add_option("files", args->files, "Results files written by `alvinn bench`")->required();
  add_suite_option(cmd, args->suite, "The suite this leaderboard is for (name or JSON file)");
  add_out_option(cmd, args->out, "Output folder (leaderboard.md, index.html)", true);
  cmd->callback([args]() { run_leaderboard(*args); });
}

}  // namespace alvinn::tools
