#include "drive/suites/suite_score.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "drive/episodes/stats.h"
#include "drive/suites/survival.h"

namespace alvinn::drive {

EpisodeScore score_episode(const ScoringCoefficients& c, const EpisodeMetrics& m, double length_m,
                           bool ok) {
  EpisodeScore s;
  if (!ok || !(length_m > 0)) {
    s.route_completion = 0;
    s.penalty = 1;
    s.driving_score = 0;
    return s;
  }
  s.route_completion = std::clamp(m.distance_m / length_m, 0.0, 1.0);
  s.penalty = std::pow(c.collision, m.collisions) * std::pow(c.intervention, m.interventions) *
              std::pow(c.lane_departure, m.lane_departures);
  if (c.rules >= 2) {
    if (m.episodes > 0) s.route_completion = std::clamp(m.route_completion(), 0.0, 1.0);
    s.penalty *= std::pow(c.red_light, m.red_lights) * std::pow(c.yield_failure, m.yield_failures) *
                 (1.0 - std::clamp(m.off_road_m / length_m, 0.0, 1.0));
  }
  s.driving_score = s.route_completion * s.penalty;
  return s;
}

AggregateScore aggregate_scores(const std::vector<ScoredEpisode>& episodes) {
  AggregateScore a;
  EpisodeMetrics sum;
  std::vector<EpisodeMetrics> driven;
  double horizon_m = 0;
  for (const auto& e : episodes) {
    ++a.episodes;
    a.driving_score += e.score.driving_score;
    a.route_completion += e.score.route_completion;
    a.penalty += e.score.penalty;
    if (!e.ok) {
      ++a.failed_episodes;
      continue;
    }
    accumulate(sum, e.metrics);
    driven.push_back(e.metrics);
    horizon_m = std::max(horizon_m, e.length_m);
  }
  if (a.episodes > 0) {
    a.driving_score /= a.episodes;
    a.route_completion /= a.episodes;
    a.penalty /= a.episodes;
  }
  a.km = sum.km();
  a.interventions = sum.interventions;
  a.collisions = sum.collisions;
  a.lane_departures = sum.lane_departures;
  a.red_lights = sum.red_lights;
  a.yield_failures = sum.yield_failures;
  a.missed_turns = sum.missed_turns;
  a.off_road = sum.off_road;
  a.off_road_m = sum.off_road_m;
  a.stuck_episodes = sum.stuck_episodes;
  a.unfinished_episodes = sum.unfinished_episodes;
  a.interventions_per_km = sum.interventions_per_km();
  a.autonomy_pct = sum.elapsed_s > 0 ? sum.autonomy_pct() : 0.0;
  a.mean_abs_offset_m = sum.mean_abs_offset_m();
  a.max_abs_offset_m = sum.max_abs_offset_m;
  int unknown = 0;
  const SurvivalCurve km = kaplan_meier(survival_observations(driven, &unknown), horizon_m);
  a.first_intervention_m = km.restricted_mean_m;
  a.first_intervention_horizon_m = km.horizon_m;
  a.first_intervention_events = km.events;
  a.first_intervention_unknown = unknown;
  return a;
}

std::string scoring_formula(const ScoringCoefficients& c) {
  char text[400];
  if (c.rules >= 2) {
    std::snprintf(text, sizeof text,
                  "route completion (up to the first missed turn) × %.2f^collisions × "
                  "%.2f^interventions × %.2f^lane departures × %.2f^red lights × "
                  "%.2f^failures to yield × (1 − off-road share of the length)",
                  c.collision, c.intervention, c.lane_departure, c.red_light, c.yield_failure);
  } else {
    std::snprintf(text, sizeof text,
                  "route completion × %.2f^collisions × %.2f^interventions × %.2f^lane departures",
                  c.collision, c.intervention, c.lane_departure);
  }
  return text;
}

}  // namespace alvinn::drive
