#include "drive/suites/suite_score.h"

#include <algorithm>
#include <cmath>

#include "drive/episodes/stats.h"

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
  s.driving_score = s.route_completion * s.penalty;
  return s;
}

AggregateScore aggregate_scores(const std::vector<ScoredEpisode>& episodes) {
  AggregateScore a;
  EpisodeMetrics sum;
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
  a.interventions_per_km = sum.interventions_per_km();
  a.autonomy_pct = sum.elapsed_s > 0 ? sum.autonomy_pct() : 0.0;
  a.mean_abs_offset_m = sum.mean_abs_offset_m();
  a.max_abs_offset_m = sum.max_abs_offset_m;
  return a;
}

}  // namespace alvinn::drive
