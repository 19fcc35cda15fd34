// leaderboard_markdown: the ranking as GitHub-flavoured Markdown tables.

#include <cstdio>
#include <string>
#include <string_view>

#include "drive/suites/suite_score.h"
#include "tools/leaderboard/board.h"

namespace alvinn::tools::leaderboard {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Appends every piece to `out` (plain appends: GCC 12 warns falsely on "literal" + string).
template <typename... Parts>
void put(std::string& out, const Parts&... parts) {
  (out.append(std::string_view(parts)), ...);
}

// Text from a results file as a table cell: no line breaks; HTML's '<', '>' and '&' as
// entities (a `<script>` name stays text); every character Markdown gives a meaning to
// (emphasis, links, code, headings, the cell's '|') escaped with a backslash.
std::string cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\n' || c == '\r') {
      out += ' ';
    } else if (c == '<') {
      out += "&lt;";
    } else if (c == '>') {
      out += "&gt;";
    } else if (c == '&') {
      out += "&amp;";
    } else if (std::string_view("\\`*_[]|~").find(c) != std::string_view::npos) {
      out += '\\';
      out += c;
    } else {
      out += c;
    }
  }
  return out;
}

std::string num(int v) { return std::to_string(v); }

std::string ci_method(const drive::BootstrapSpec& s) {
  return "percentile bootstrap over episodes, " + std::to_string(s.resamples) +
         " resamples, seed " + std::to_string(s.seed);
}
std::string num(std::size_t v) { return std::to_string(v); }

}  // namespace

std::string leaderboard_markdown(const Leaderboard& b) {
  const auto& sc = b.suite.scoring;
  const std::string suite = b.suite.full_name();
  std::string md;
  put(md, "# Leaderboard — ", suite, "\n\n");
  put(md, "Suite `", suite, "` (hash `", b.suite_hash, "`): ", cell(b.suite.description), " ",
      num(b.suite.episode_count()), " episodes per entry.\n\n");
  put(md, "Driving Score = ", drive::scoring_formula(sc),
      " per episode, averaged over the episodes (docs/SCORING.md). Ties "
      "(equal at 4 decimals) go to fewer interventions/km, then fewer collisions, then "
      "the name.\n\n");

  put(md, "Board method ", num(kBoardMethodVersion),
      " (docs/SCORING.md). Every figure with its 95 % confidence interval [low, high]: ",
      ci_method(b.bootstrap),
      ". The rank is a range (\"2–3\") where the paired bootstrap of the Driving Score "
      "difference over the suite's shared episodes cannot tell the entry apart from those "
      "ranks; the first column is the entry's place in the sorted order. First intervention = "
      "Kaplan–Meier restricted mean distance to the first intervention, up to the episode "
      "length (episodes without one are censored at their distance).\n\n");
  put(md,
      "| Rank | # | Entry | Driving Score | Route completion | Penalty | Interventions/km | "
      "Autonomy % | First intervention [m] | Collisions | Lane departures | "
      "Mean \\|offset\\| [m] | km | Failed | Model hash |\n",
      "|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
  for (std::size_t i = 0; i < b.ranked.size(); ++i) {
    const Entry& e = b.ranked[i];
    const auto& t = e.total;
    const std::string hash = e.who.model_hash.empty() ? std::string("—") : cell(e.who.model_hash);
    const auto ci = [&](std::size_t k, const char* f) {
      if (i >= b.intervals.size()) return fmt(f, drive::figure_of(t, drive::kAllFigures[k]));
      const drive::Interval& v = b.intervals[i][k];
      return fmt(f, v.value) + " [" + fmt(f, v.low) + ", " + fmt(f, v.high) + "]";
    };
    const std::string rank = i < b.ranks.size() ? rank_text(b.ranks[i]) : num(i + 1);
    put(md, "| ", rank, " | ", num(i + 1), " | ", cell(e.who.name), " | ", ci(0, "%.4f"), " | ",
        ci(1, "%.4f"), " | ", ci(2, "%.4f"), " | ", ci(3, "%.2f"), " | ", ci(4, "%.2f"), " | ",
        ci(5, "%.0f"), " | ", num(t.collisions), " | ", num(t.lane_departures), " | ",
        fmt("%.3f", t.mean_abs_offset_m), " | ", fmt("%.2f", t.km), " | ", num(t.failed_episodes),
        " | ", hash, " |\n");
  }
  if (b.neighbour_differences.size() + 1 == b.ranked.size() && b.ranked.size() > 1) {
    put(md, "\nNeighbours, Driving Score difference (paired bootstrap, 95 %):\n\n");
    for (std::size_t i = 0; i + 1 < b.ranked.size(); ++i) {
      const drive::Interval& d = b.neighbour_differences[i];
      const bool apart = d.low > 0 || d.high < 0;
      put(md, "- ", cell(b.ranked[i].who.name), " − ", cell(b.ranked[i + 1].who.name), ": ",
          fmt("%+.4f", d.value), " [", fmt("%+.4f", d.low), ", ", fmt("%+.4f", d.high), "] — ",
          apart ? "told apart" : "**cannot be told apart**", "\n");
    }
  }
  if (b.ranked.empty()) put(md, "\n(no accepted results)\n");
  // Scoring rules 2 (standard-v2): CARLA's infractions, counted over all episodes.
  if (sc.rules >= 2 && !b.ranked.empty()) {
    put(md, "\nInfractions (", suite, ", all episodes):\n\n",
        "| # | Entry | Red lights | Failures to yield | Missed turns | Off-road (events) | "
        "Off-road [m] | Stuck episodes | Unfinished episodes |\n",
        "|---:|---|---:|---:|---:|---:|---:|---:|---:|\n");
    for (std::size_t i = 0; i < b.ranked.size(); ++i) {
      const auto& t = b.ranked[i].total;
      put(md, "| ", num(i + 1), " | ", cell(b.ranked[i].who.name), " | ", num(t.red_lights), " | ",
          num(t.yield_failures), " | ", num(t.missed_turns), " | ", num(t.off_road), " | ",
          fmt("%.1f", t.off_road_m), " | ", num(t.stuck_episodes), " | ",
          num(t.unfinished_episodes), " |\n");
    }
  }
  bool verified = false;
  for (const Entry& e : b.ranked) verified = verified || !e.verification.empty();
  if (verified) {
    put(md, "\n`alvinn leaderboard --verify` ran every entry's suite again:\n\n");
    for (const Entry& e : b.ranked)
      put(md, "- ", cell(e.who.name), ": ", cell(e.verification), "\n");
  }

  if (!b.ranked.empty()) {
    put(md, "\n## Per scenario — Driving Score (interventions/km)\n\n| # | Entry |");
    std::string rule = "|---:|---|";
    for (const auto& g : b.ranked.front().scenarios) {
      put(md, " ", cell(g.id), " |");
      rule += "---:|";
    }
    put(md, "\n", rule, "\n");
    for (std::size_t i = 0; i < b.ranked.size(); ++i) {
      const Entry& e = b.ranked[i];
      put(md, "| ", num(i + 1), " | ", cell(e.who.name), " |");
      for (const auto& g : e.scenarios) {
        put(md, " ", fmt("%.3f", g.score.driving_score), " (",
            fmt("%.2f", g.score.interventions_per_km), ") |");
      }
      put(md, "\n");
    }

    put(md, "\n## Per condition — Driving Score\n\n| Condition | Episodes |");
    std::string rule2 = "|---|---:|";
    for (const auto& e : b.ranked) {
      put(md, " ", cell(e.who.name), " |");
      rule2 += "---:|";
    }
    put(md, "\n", rule2, "\n");
    for (std::size_t c = 0; c < b.suite.conditions.size(); ++c) {
      put(md, "| ", cell(b.suite.conditions[c].id), " | ", num(b.suite.conditions[c].seeds.size()),
          " |");
      for (const auto& e : b.ranked) {
        put(md, " ", fmt("%.3f", e.conditions[c].score.driving_score), " |");
      }
      put(md, "\n");
    }

    put(md,
        "\n## Entries\n\n| Entry | Policy | Model file | Results file | Program | Created (UTC) |\n"
        "|---|---|---|---|---|---|\n");
    for (const auto& e : b.ranked) {
      const std::string model =
          e.who.model_file.empty() ? std::string("—") : cell(e.who.model_file);
      put(md, "| ", cell(e.who.name), " | ", cell(e.who.policy), " | ", model, " | ", cell(e.file),
          " | ", cell(e.program_version), " | ", cell(e.created_utc), " |\n");
    }
  }

  if (!b.rejected.empty()) {
    put(md, "\n## Rejected results files\n\n");
    for (const auto& e : b.rejected) {
      put(md, "- **REJECTED** ", cell(e.file));
      if (!e.who.name.empty()) put(md, " (", cell(e.who.name), ")");
      put(md, ":");
      for (const auto& p : e.problems) put(md, " ", cell(p), ";");
      put(md, "\n");
    }
  }
  put(md, "\n_Generated by ", b.generated_by, " (`alvinn leaderboard`)._\n");
  return md;
}

}  // namespace alvinn::tools::leaderboard
