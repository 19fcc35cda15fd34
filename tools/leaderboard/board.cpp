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
  return b;
}

}  // namespace alvinn::tools::leaderboard
