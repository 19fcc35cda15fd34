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

TEST(Score, V2MultipliesCarlaInfractionsAndTakesTheEpisodesRouteCompletion) {
  ScoringCoefficients v1, v2;
  v2.rules = 2;
  EpisodeMetrics m = driven(1000, 1, 0, 0);
  m.red_lights = 2;
  m.yield_failures = 1;
  m.off_road_m = 100;  // a tenth of the length
  m.missed_turns = 1;
  m.episodes = 1;
  m.sum_route_completion = 0.4;  // the first missed turn came after 400 m
  const auto s1 = score_episode(v1, m, 1000, true);
  EXPECT_DOUBLE_EQ(s1.route_completion, 1.0);  // v1: the distance, as it always was
  EXPECT_NEAR(s1.penalty, 0.70, 1e-15);        // v1: red lights and the rest do not count
  const auto s2 = score_episode(v2, m, 1000, true);
  EXPECT_DOUBLE_EQ(s2.route_completion, 0.4);
  EXPECT_NEAR(s2.penalty, 0.70 * 0.70 * 0.70 * 0.70 * 0.9, 1e-15);
  EXPECT_NEAR(s2.driving_score, 0.4 * 0.70 * 0.70 * 0.70 * 0.70 * 0.9, 1e-15);
  // Metrics written before route completion existed: the distance's share.
  EpisodeMetrics old = driven(500, 0, 0, 0);
  EXPECT_DOUBLE_EQ(score_episode(v2, old, 1000, true).route_completion, 0.5);
  EXPECT_NE(scoring_formula(v2).find("0.70^red lights"), std::string::npos);
  EXPECT_EQ(scoring_formula(v1).find("red"), std::string::npos);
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
