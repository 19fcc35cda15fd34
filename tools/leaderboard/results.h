#pragma once
// Benchmark results files (RESULTS.json): what `alvinn bench` writes and `alvinn leaderboard`
// reads. The file names the program version, the suite (name, version, hash), the policy
// (model file hash) and the seeds, holds per-episode metrics and scores plus aggregates, and
// carries a results hash over all of it (except the "run" block with the timestamp), so a
// hand edit is detectable. Reading re-derives every score from the episodes.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/output_files.h"
#include "drive/episodes/stats.h"
#include "drive/suites/suite.h"
#include "drive/suites/suite_score.h"

namespace alvinn::tools::leaderboard {

inline constexpr int kResultsFormatVersion = 1;

// Largest results file read [bytes] (a suite of thousands of episodes); a larger one is
// rejected unread.
inline constexpr std::uintmax_t kMaxResultsBytes = std::uintmax_t{64} << 20;

// Results files as an output kind (common/output_files.h): JSON whose "format" is ours.
extern const FileKind kResultsFileKind;

// Who was benchmarked.
struct EntryIdentity {
  std::string name;        // leaderboard name, e.g. "DAgger-CNN"
  std::string policy;      // "expert" or "model"
  std::string model_file;  // file name of the model ("" for the expert)
  std::string model_hash;  // FNV-1a 64 of the model file's bytes, hex ("" for the expert)
};

// FNV-1a 64 of a file's bytes as hex. Throws alvinn::Error naming the file when unreadable.
std::string file_hash(const std::string& path);

// The results file text (pretty JSON, ending in a newline) for `outcomes` of `suite` (in
// suite_episodes order). `created_utc` and `workers` go into the unhashed "run" block.
// An aggregate score as the JSON object used in results files and in the page data.
nlohmann::json aggregate_json(const drive::AggregateScore& a);

std::string results_json(const drive::Suite& suite, const EntryIdentity& who,
                         const std::vector<drive::EpisodeOutcome>& outcomes, int workers,
                         const std::string& created_utc);

// The current time as ISO 8601 UTC ("2026-12-13T21:05:00Z").
std::string utc_now();

// Aggregate of one group of episodes (a scenario or a condition).
struct GroupScore {
  std::string id;  // scenario name or condition id
  drive::AggregateScore score;
};

// One results file as the leaderboard sees it. `problems` non-empty means rejected.
struct Entry {
  std::string file;
  EntryIdentity who;
  std::string program_version;
  std::string suite_full_name, suite_hash;
  std::string created_utc;
  drive::AggregateScore total;         // recomputed from the episodes
  std::vector<GroupScore> scenarios;   // per scenario, in suite order
  std::vector<GroupScore> conditions;  // per condition, in suite order
  // Every episode as the file has it (suite_episodes order), for `leaderboard --verify`.
  std::vector<drive::ScoredEpisode> episodes;
  std::vector<std::string> problems;  // why the file is rejected (empty: accepted)
  std::string verification;           // what `--verify` found ("" = not verified)
  bool accepted() const { return problems.empty(); }
};

// Reads and checks `path` against `board` (the suite of the leaderboard): size, format, suite
// name/version/hash, results hash, a model entry's plain model file name and hash, episodes
// matching the suite's seeds with every metric in its range (a field named in each problem,
// drive::metrics_from_json_checked), stored aggregate equal to the recomputed one. Never
// throws: the reasons go into problems.
Entry read_results(const std::string& path, const drive::Suite& board);

// The scenario (track) a condition drives on: the built-in name, or "netgen-<generator>".
std::string condition_track(const drive::SuiteCondition& c);

}  // namespace alvinn::tools::leaderboard
