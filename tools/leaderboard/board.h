#pragma once
// A leaderboard: the accepted results files of one suite ranked by Driving Score, plus the
// rejected files with their reasons. Tie rule (docs/SCORING.md): Driving Score compared at
// the 4 decimals shown, then fewer interventions per km, then fewer collisions, then name.

#include <string>
#include <vector>

#include "common/output_files.h"
#include "drive/suites/suite.h"
#include "drive/suites/suite_bootstrap.h"
#include "tools/leaderboard/results.h"

namespace alvinn::tools::leaderboard {

// The two pages as output kinds (common/output_files.h): a page is replaced only by a new
// one, never a file of someone else's that happens to have the name.
extern const FileKind kLeaderboardMarkdownKind;
extern const FileKind kLeaderboardHtmlKind;

// What the board shows and how (docs/SCORING.md, "board method"): 2 = intervals and rank
// ranges by the seeded bootstrap; 1 = point figures only.
inline constexpr int kBoardMethodVersion = 2;

struct Leaderboard {
  drive::Suite suite;
  std::string suite_hash;
  std::vector<Entry> ranked;    // accepted entries, best first
  std::vector<Entry> rejected;  // in the order given
  std::string generated_by;     // "alvinn 0.1.0"
  // Uncertainty (docs/SCORING.md, "Confidence intervals"): per ranked entry the interval of
  // every figure (drive::kAllFigures order), its rank range by the paired bootstrap of the
  // Driving Score, and for each neighbour pair (ranked[i], ranked[i + 1]) the interval of
  // their Driving Score difference.
  drive::BootstrapSpec bootstrap;
  std::vector<std::vector<drive::Interval>> intervals;
  std::vector<drive::RankRange> ranks;
  std::vector<drive::Interval> neighbour_differences;
};

// "3", or "2–4" when the entry cannot be told apart from those ranks (an en dash).
std::string rank_text(const drive::RankRange& r);

// True if `a` ranks before `b` (the tie rule above).
bool ranks_before(const Entry& a, const Entry& b);

// Splits `entries` into ranked (sorted, stable) and rejected.
Leaderboard build_leaderboard(const drive::Suite& suite, std::vector<Entry> entries);

// The Markdown page (leaderboard.md): suite, ranking, per-scenario and per-condition tables,
// rejected files.
std::string leaderboard_markdown(const Leaderboard& board);

// The self-contained HTML page (index.html): the data as embedded JSON, the page's own CSS
// and JS (sortable table, per-scenario breakdown, SVG charts); loads nothing from anywhere.
std::string leaderboard_html(const Leaderboard& board);

// The leaderboard's data as JSON (what the HTML page embeds).
std::string leaderboard_json(const Leaderboard& board);

}  // namespace alvinn::tools::leaderboard
