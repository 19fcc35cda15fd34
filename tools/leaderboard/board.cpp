#include "tools/leaderboard/board.h"

#include <algorithm>
#include <cmath>

namespace alvinn::tools::leaderboard {
namespace {

long long ds_key(const Entry& e) { return std::llround(e.total.driving_score * 1e4); }

}  // namespace

const FileKind kLeaderboardMarkdownKind = {"leaderboard page", [](const std::filesystem::path& p) {
                                             return file_head(p, 16).starts_with("# Leaderboard ");
                                           }};
const FileKind kLeaderboardHtmlKind = {
    "leaderboard page", [](const std::filesystem::path& p) {
      return file_head(p, 1024).find("<title>alvinn leaderboard</title>") != std::string::npos;
    }};

std::string rank_text(const drive::RankRange& r) {
  if (r.best == r.worst) return std::to_string(r.best);
  return std::to_string(r.best) + "\u2013" + std::to_string(r.worst);
}

bool ranks_before(const Entry& a, const Entry& b) {
  if (ds_key(a) != ds_key(b)) return ds_key(a) > ds_key(b);
  if (a.total.interventions_per_km != b.total.interventions_per_km) {
    return a.total.interventions_per_km < b.total.interventions_per_km;
  }
  if (a.total.collisions != b.total.collisions) return a.total.collisions < b.total.collisions;
  return a.who.name < b.who.name;
}

Leaderboard build_leaderboard(const drive::Suite& suite, std::vector<Entry> entries) {
  Leaderboard b;
  b.suite = suite;
  b.suite_hash = suite_hash(suite);
  b.generated_by = std::string("alvinn ") + ALVINN_VERSION;
  for (auto& e : entries) (e.accepted() ? b.ranked : b.rejected).push_back(std::move(e));
  std::stable_sort(b.ranked.begin(), b.ranked.end(), ranks_before);
  // Every accepted entry has the suite's episodes in suite order (read_results checks it), so
  // episode i is the same condition and seed for all: the pairs are over shared episodes.
  std::vector<std::vector<drive::ScoredEpisode>> episodes;
  for (const auto& e : b.ranked) {
    episodes.push_back(e.episodes);
    b.intervals.push_back(drive::bootstrap_intervals(e.episodes, b.bootstrap));
  }
  b.ranks = drive::rank_ranges(episodes, drive::Figure::kDrivingScore, b.bootstrap);
  for (std::size_t i = 0; i + 1 < episodes.size(); ++i) {
    b.neighbour_differences.push_back(drive::paired_difference(
        episodes[i], episodes[i + 1], drive::Figure::kDrivingScore, b.bootstrap));
  }
  return b;
}

}  // namespace alvinn::tools::leaderboard
