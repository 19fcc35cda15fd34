#include <gtest/gtest.h>

#include <cmath>

#include "drive/suites/suite_score.h"

namespace alvinn::drive {
namespace {

EpisodeMetrics driven(double metres, int interventions, int collisions, int departures) {
  EpisodeMetrics m;
  m.distance_m = metres;
  m.elapsed_s = metres / 10.0;
  m.steps = static_cast<std::int64_t>(m.elapsed_s * 10);
  m.interventions = interventions;
  m.collisions = collisions;
  m.lane_departures = departures;
  m.sum_abs_offset_m = 0.2 * m.steps;
  m.max_abs_offset_m = 0.8;
  return m;
}

TEST(Score, CleanEpisodeScoresItsRouteCompletion) {
  const ScoringCoefficients c;
  const auto full = score_episode(c, driven(1000, 0, 0, 0), 1000, true);
  EXPECT_DOUBLE_EQ(full.route_completion, 1.0);
  EXPECT_DOUBLE_EQ(full.penalty, 1.0);
  EXPECT_DOUBLE_EQ(full.driving_score, 1.0);
  const auto part = score_episode(c, driven(250, 0, 0, 0), 1000, true);
  EXPECT_DOUBLE_EQ(part.route_completion, 0.25);
  EXPECT_DOUBLE_EQ(part.driving_score, 0.25);
  // Overshooting the last step does not earn more than the whole route.
  EXPECT_DOUBLE_EQ(score_episode(c, driven(1003, 0, 0, 0), 1000, true).route_completion, 1.0);
}

TEST(Score, PenaltiesMultiplyOncePerInfraction) {
  const ScoringCoefficients c;
  const auto s = score_episode(c, driven(1000, 1, 2, 3), 1000, true);
  const double want = 0.60 * 0.60 * 0.70 * 0.95 * 0.95 * 0.95;
  EXPECT_NEAR(s.penalty, want, 1e-15);
  EXPECT_NEAR(s.driving_score, want, 1e-15);
}

TEST(Score, FailedEpisodeScoresZero) {
  const auto s = score_episode(ScoringCoefficients{}, driven(1000, 0, 0, 0), 1000, false);
  EXPECT_EQ(s.driving_score, 0.0);
  EXPECT_EQ(s.route_completion, 0.0);
}

TEST(Score, AggregateAveragesScoresAndSumsCounts) {
  const ScoringCoefficients c;
  std::vector<ScoredEpisode> eps;
  eps.push_back({driven(1000, 0, 0, 0), score_episode(c, driven(1000, 0, 0, 0), 1000, true), true});
  eps.push_back({driven(1000, 2, 1, 2), score_episode(c, driven(1000, 2, 1, 2), 1000, true), true});
  eps.push_back({EpisodeMetrics{}, score_episode(c, EpisodeMetrics{}, 1000, false), false});
  const auto a = aggregate_scores(eps);
  EXPECT_EQ(a.episodes, 3);
  EXPECT_EQ(a.failed_episodes, 1);
  const double ds2 = 0.60 * 0.70 * 0.70 * 0.95 * 0.95;
  EXPECT_NEAR(a.driving_score, (1.0 + ds2 + 0.0) / 3.0, 1e-15);
  EXPECT_NEAR(a.route_completion, 2.0 / 3.0, 1e-15);
  EXPECT_DOUBLE_EQ(a.km, 2.0);
  EXPECT_EQ(a.interventions, 2);
  EXPECT_EQ(a.collisions, 1);
  EXPECT_EQ(a.lane_departures, 2);
  EXPECT_DOUBLE_EQ(a.interventions_per_km, 1.0);
  // PilotNet autonomy on the sums: 2 interventions in 200 s.
  EXPECT_NEAR(a.autonomy_pct, (1.0 - 2 * 6.0 / 200.0) * 100.0, 1e-12);
  EXPECT_NEAR(a.mean_abs_offset_m, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(a.max_abs_offset_m, 0.8);
}

TEST(Score, EmptyAggregateIsZero) {
  const auto a = aggregate_scores({});
  EXPECT_EQ(a.episodes, 0);
  EXPECT_EQ(a.driving_score, 0.0);
  EXPECT_EQ(a.autonomy_pct, 0.0);
}

}  // namespace
}  // namespace alvinn::drive
