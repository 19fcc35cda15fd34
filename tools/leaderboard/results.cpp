#include "tools/leaderboard/results.h"

#include <cmath>
#include <ctime>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/hash.h"
#include "common/names.h"
#include "common/problems.h"
#include "common/text_file.h"

namespace alvinn::tools::leaderboard {
namespace {

using nlohmann::json;

// The hash covers the canonical (sorted, compact) dump of everything but the unhashed parts.
std::string hash_of(json j) {
  j.erase("results_hash");
  j.erase("run");
  return hex64(fnv1a64_text(j.dump()));
}

// Per-track and per-condition aggregates of scored episodes in suite order.
void group_scores(const drive::Suite& suite, const std::vector<drive::SuiteEpisode>& eps,
                  const std::vector<drive::ScoredEpisode>& scored, std::vector<GroupScore>& tracks,
                  std::vector<GroupScore>& conditions) {
  std::vector<std::string> track_ids;
  for (const auto& c : suite.conditions) {
    const std::string t = condition_track(c);
    bool seen = false;
    for (const auto& x : track_ids) seen = seen || x == t;
    if (!seen) track_ids.push_back(t);
  }
  for (const auto& t : track_ids) {
    std::vector<drive::ScoredEpisode> group;
    for (std::size_t i = 0; i < eps.size(); ++i) {
      if (condition_track(suite.conditions[eps[i].condition]) == t) group.push_back(scored[i]);
    }
    tracks.push_back({t, drive::aggregate_scores(group)});
  }
  for (std::size_t c = 0; c < suite.conditions.size(); ++c) {
    std::vector<drive::ScoredEpisode> group;
    for (std::size_t i = 0; i < eps.size(); ++i) {
      if (eps[i].condition == static_cast<int>(c)) group.push_back(scored[i]);
    }
    conditions.push_back({suite.conditions[c].id, drive::aggregate_scores(group)});
  }
}

json groups_json(const std::vector<GroupScore>& groups) {
  json out = json::array();
  for (const auto& g : groups)
    out.push_back({{"id", g.id}, {"aggregate", aggregate_json(g.score)}});
  return out;
}

}  // namespace

const FileKind kResultsFileKind = {
    "results file", [](const std::filesystem::path& p) {
      try {
        const json j = json::parse(read_text_file(p, kMaxResultsBytes));
        return j.is_object() && j.value("format", "") == "alvinn-bench-results";
      } catch (const std::exception&) {
        return false;
      }
    }};

json aggregate_json(const drive::AggregateScore& a) {
  return json{{"episodes", a.episodes},
              {"failed_episodes", a.failed_episodes},
              {"driving_score", a.driving_score},
              {"route_completion", a.route_completion},
              {"penalty", a.penalty},
              {"km", a.km},
              {"interventions", a.interventions},
              {"collisions", a.collisions},
              {"lane_departures", a.lane_departures},
              {"red_lights", a.red_lights},
              {"yield_failures", a.yield_failures},
              {"missed_turns", a.missed_turns},
              {"off_road", a.off_road},
              {"off_road_m", a.off_road_m},
              {"stuck_episodes", a.stuck_episodes},
              {"unfinished_episodes", a.unfinished_episodes},
              {"interventions_per_km", a.interventions_per_km},
              {"autonomy_pct", a.autonomy_pct},
              {"mean_abs_offset_m", a.mean_abs_offset_m},
              {"max_abs_offset_m", a.max_abs_offset_m},
              {"first_intervention_m", a.first_intervention_m},
              {"first_intervention_horizon_m", a.first_intervention_horizon_m},
              {"first_intervention_events", a.first_intervention_events},
              {"first_intervention_unknown", a.first_intervention_unknown}};
}

std::string condition_track(const drive::SuiteCondition& c) {
  return c.kind == drive::NetworkKind::kBuiltin ? c.scenario : "netgen-" + c.generator;
}

std::string file_hash(const std::string& path) { return hex64(file_fnv1a64(path)); }

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string results_json(const drive::Suite& suite, const EntryIdentity& who,
                         const std::vector<drive::EpisodeOutcome>& outcomes, int workers,
                         const std::string& created_utc) {
  const auto eps = drive::suite_episodes(suite);
  if (outcomes.size() != eps.size()) {
    throw Error(suite.full_name(), "outcomes do not match the suite's episodes");
  }
  json episodes = json::array();
  std::vector<drive::ScoredEpisode> scored;
  std::vector<std::uint64_t> seeds;
  for (std::size_t i = 0; i < eps.size(); ++i) {
    const drive::SuiteCondition& c = suite.conditions[eps[i].condition];
    const drive::EpisodeOutcome& o = outcomes[i];
    drive::ScoredEpisode s;
    s.ok = o.ok;
    s.length_m = c.length_m;
    if (o.ok) s.metrics = o.result.metrics;
    s.score = drive::score_episode(suite.scoring, s.metrics, c.length_m, o.ok);
    scored.push_back(s);
    seeds.push_back(eps[i].seed);
    json e{{"index", eps[i].index},
           {"condition", c.id},
           {"track", condition_track(c)},
           {"seed", eps[i].seed},
           {"ok", o.ok},
           {"attempts", o.attempts},
           {"failures", o.failures},
           {"end_reason", o.ok ? o.result.end_reason : "failed"},
           {"metrics", drive::metrics_to_json(s.metrics)},
           {"score",
            {{"route_completion", s.score.route_completion},
             {"penalty", s.score.penalty},
             {"driving_score", s.score.driving_score}}}};
    episodes.push_back(std::move(e));
  }
  std::vector<GroupScore> tracks, conditions;
  group_scores(suite, eps, scored, tracks, conditions);
  json j{{"format", "alvinn-bench-results"},
         {"format_version", kResultsFormatVersion},
         {"program", {{"name", "alvinn"}, {"version", ALVINN_VERSION}}},
         {"suite",
          {{"name", suite.name},
           {"version", suite.version},
           {"full_name", suite.full_name()},
           {"hash", suite_hash(suite)}}},
         {"entry",
          {{"name", who.name},
           {"policy", who.policy},
           {"model_file", who.model_file},
           {"model_hash", who.model_hash}}},
         {"seeds", seeds},
         {"episodes", std::move(episodes)},
         {"scenarios", groups_json(tracks)},
         {"conditions", groups_json(conditions)},
         {"aggregate", aggregate_json(drive::aggregate_scores(scored))},
         {"run", {{"created_utc", created_utc}, {"workers", workers}}}};
  j["results_hash"] = hash_of(j);
  return j.dump(1) + "\n";
}

Entry read_results(const std::string& path, const drive::Suite& board) {
  Entry e;
  e.file = path;
  std::string text;
  try {
    text = read_text_file(path, kMaxResultsBytes);
  } catch (const Error& ex) {
    e.problems.push_back(std::string("cannot read the file (") + ex.what() + ")");
    return e;
  }
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& ex) {
    e.problems.push_back(std::string("not valid JSON: ") + ex.what());
    return e;
  }
  try {
    if (j.value("format", "") != "alvinn-bench-results") {
      e.problems.push_back("not an alvinn bench results file (format field)");
      return e;
    }
    // Compared as JSON: get<int>() of 1e22 would be undefined behaviour, of 1.5 would be 1.
    if (j.at("format_version") != json(kResultsFormatVersion)) {
      e.problems.push_back("results format version " + j.at("format_version").dump() +
                           " is not the supported " + std::to_string(kResultsFormatVersion));
      return e;
    }
    e.who.name = j.at("entry").at("name").get<std::string>();
    e.who.policy = j.at("entry").at("policy").get<std::string>();
    e.who.model_file = j.at("entry").at("model_file").get<std::string>();
    e.who.model_hash = j.at("entry").at("model_hash").get<std::string>();
    if (e.who.policy == "model") {
      // `leaderboard --verify` finds the model by this name and hash: a plain name only.
      if (!is_plain_name(e.who.model_file))
        e.problems.push_back("entry." + plain_name_message(e.who.model_file, "model_file"));
      if (e.who.model_hash.size() != 16 ||
          e.who.model_hash.find_first_not_of("0123456789abcdef") != std::string::npos)
        e.problems.push_back("entry.model_hash: expected 16 lower-case hex digits");
    } else if (e.who.policy != "expert") {
      e.problems.push_back("entry.policy: '" + e.who.policy + "' is neither expert nor model");
    }
    e.program_version = j.at("program").at("version").get<std::string>();
    e.suite_full_name = j.at("suite").at("full_name").get<std::string>();
    e.suite_hash = j.at("suite").at("hash").get<std::string>();
    if (j.contains("run")) e.created_utc = j["run"].value("created_utc", "");

    const std::string stored_hash = j.at("results_hash").get<std::string>();
    if (hash_of(j) != stored_hash) {
      e.problems.push_back("results hash does not match the contents: the file was edited");
    }
    if (e.suite_full_name != board.full_name()) {
      e.problems.push_back("ran suite " + e.suite_full_name + ", this leaderboard is for " +
                           board.full_name());
      return e;
    }
    if (e.suite_hash != suite_hash(board)) {
      e.problems.push_back("suite hash " + e.suite_hash + " differs from " + board.full_name() +
                           "'s " + suite_hash(board) + " (a changed suite definition)");
      return e;
    }

    // Re-derive every score from the episodes' raw metrics and the board's suite.
    const auto eps = drive::suite_episodes(board);
    const json& ej = j.at("episodes");
    if (ej.size() != eps.size()) {
      e.problems.push_back("has " + std::to_string(ej.size()) + " episodes, the suite has " +
                           std::to_string(eps.size()));
      return e;
    }
    std::vector<drive::ScoredEpisode> scored;
    Problems ranges;
    for (std::size_t i = 0; i < eps.size(); ++i) {
      const drive::SuiteCondition& c = board.conditions[eps[i].condition];
      if (!ej[i].is_object() || ej[i].value("condition", json()) != c.id ||
          ej[i].value("seed", json()) != eps[i].seed) {
        e.problems.push_back("episode " + std::to_string(i) + " is not the suite's (" + c.id +
                             ", seed " + std::to_string(eps[i].seed) + ")");
        return e;
      }
      drive::ScoredEpisode s;
      s.ok = ej[i].at("ok").get<bool>();
      s.length_m = c.length_m;
      s.metrics = drive::metrics_from_json_checked(
          ej[i].at("metrics"), "episodes[" + std::to_string(i) + "].metrics", ranges);
      s.score = drive::score_episode(board.scoring, s.metrics, c.length_m, s.ok);
      scored.push_back(s);
    }
    if (!ranges.empty()) {
      e.problems.insert(e.problems.end(), ranges.list().begin(), ranges.list().end());
      return e;
    }
    e.episodes = scored;
    e.total = drive::aggregate_scores(scored);
    group_scores(board, eps, scored, e.scenarios, e.conditions);
    const double stored_ds = j.at("aggregate").at("driving_score").get<double>();
    if (!(std::abs(stored_ds - e.total.driving_score) <= 1e-9)) {
      e.problems.push_back("stored Driving Score " + std::to_string(stored_ds) +
                           " differs from the one recomputed from its episodes " +
                           std::to_string(e.total.driving_score));
    }
  } catch (const json::exception& ex) {
    e.problems.push_back(std::string("malformed results file: ") + ex.what());
  }
  return e;
}

}  // namespace alvinn::tools::leaderboard
