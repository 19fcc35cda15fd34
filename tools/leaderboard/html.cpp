// leaderboard_json and leaderboard_html: the page data and the self-contained page.

#include <nlohmann/json.hpp>
#include <string>

#include "drive/suites/suite_score.h"
#include "tools/leaderboard/board.h"
#include "tools/leaderboard/page_template.h"
#include "tools/leaderboard/results.h"

namespace alvinn::tools::leaderboard {
namespace {

using nlohmann::json;

json groups(const std::vector<GroupScore>& g) {
  json out = json::array();
  for (const auto& x : g) out.push_back(aggregate_json(x.score));
  return out;
}

}  // namespace

std::string leaderboard_json(const Leaderboard& b) {
  json conds = json::array();
  json tracks = json::array();
  for (const auto& c : b.suite.conditions) {
    conds.push_back({{"id", c.id},
                     {"track", condition_track(c)},
                     {"traffic", c.traffic_label},
                     {"traffic_vehicles", c.traffic_vehicles},
                     {"appearance", c.appearance_randomised ? "randomised" : "clear"},
                     {"length_m", c.length_m},
                     {"episodes", c.seeds.size()}});
    const std::string t = condition_track(c);
    bool seen = false;
    for (const auto& x : tracks) seen = seen || x.get<std::string>() == t;
    if (!seen) tracks.push_back(t);
  }
  json entries = json::array();
  for (std::size_t i = 0; i < b.ranked.size(); ++i) {
    const Entry& e = b.ranked[i];
    json intervals = json::object();
    if (i < b.intervals.size()) {
      for (std::size_t k = 0; k < std::size(drive::kAllFigures); ++k) {
        const drive::Interval& v = b.intervals[i][k];
        intervals[drive::figure_key(drive::kAllFigures[k])] = {
            {"value", v.value}, {"low", v.low}, {"high", v.high}};
      }
    }
    const std::string rank = i < b.ranks.size() ? rank_text(b.ranks[i]) : std::to_string(i + 1);
    entries.push_back({{"rank", i + 1},
                       {"rank_text", rank},
                       {"intervals", std::move(intervals)},
                       {"name", e.who.name},
                       {"policy", e.who.policy},
                       {"model_file", e.who.model_file},
                       {"model_hash", e.who.model_hash},
                       {"file", e.file},
                       {"program_version", e.program_version},
                       {"created_utc", e.created_utc},
                       {"verification", e.verification},
                       {"total", aggregate_json(e.total)},
                       {"scenarios", groups(e.scenarios)},
                       {"conditions", groups(e.conditions)}});
  }
  json neighbours = json::array();
  for (std::size_t i = 0; i < b.neighbour_differences.size() && i + 1 < b.ranked.size(); ++i) {
    const drive::Interval& d = b.neighbour_differences[i];
    neighbours.push_back({{"a", b.ranked[i].who.name},
                          {"b", b.ranked[i + 1].who.name},
                          {"difference", d.value},
                          {"low", d.low},
                          {"high", d.high},
                          {"apart", d.low > 0 || d.high < 0}});
  }
  json rejected = json::array();
  for (const auto& e : b.rejected) {
    rejected.push_back({{"file", e.file}, {"name", e.who.name}, {"problems", e.problems}});
  }
  const auto& sc = b.suite.scoring;
  const json j{{"suite",
                {{"full_name", b.suite.full_name()},
                 {"hash", b.suite_hash},
                 {"description", b.suite.description},
                 {"episodes", b.suite.episode_count()},
                 {"scoring",
                  {{"collision", sc.collision},
                   {"intervention", sc.intervention},
                   {"lane_departure", sc.lane_departure},
                   {"formula", drive::scoring_formula(sc)}}},
                 {"conditions", std::move(conds)}}},
               {"tracks", std::move(tracks)},
               {"entries", std::move(entries)},
               {"rejected", std::move(rejected)},
               {"neighbours", std::move(neighbours)},
               {"bootstrap",
                {{"method", kBoardMethodVersion},
                 {"resamples", b.bootstrap.resamples},
                 {"seed", b.bootstrap.seed},
                 {"level", b.bootstrap.level}}},
               {"generated_by", b.generated_by}};
  return j.dump(-1, ' ', true);
}

std::string leaderboard_html(const Leaderboard& b) {
  // Inside <script> the data must not close the element: escape the HTML-special
  // characters as JSON \u escapes (the JSON is ASCII already, so nothing else can break it).
  std::string data;
  for (char c : leaderboard_json(b)) {
    if (c == '<') {
      data += "\\u003c";
    } else if (c == '>') {
      data += "\\u003e";
    } else if (c == '&') {
      data += "\\u0026";
    } else {
      data += c;
    }
  }
  return std::string(kPageHead) + data + kPageTail;
}

}  // namespace alvinn::tools::leaderboard
