// The distance to the first intervention (Kaplan–Meier with right-censoring) and the
// leaderboard's bootstrap intervals, on hand-made data with known answers.

#include "drive/suites/survival.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "drive/episodes/stats.h"
#include "drive/suites/suite_bootstrap.h"

namespace alvinn::drive {
namespace {

TEST(Survival, KaplanMeierOnCensoredDataGivesTheHandComputedCurve) {
  // 100 event, 200 censored, 300 event, 400 censored. At 100: 4 at risk, S = 3/4; at 300: 2
  // at risk (300, 400), S = 3/4 * 1/2 = 3/8. Restricted mean to 400:
  // 100*1 + 200*3/4 + 100*3/8 = 287.5; median 300; plain mean 250.
  const auto c = kaplan_meier({{300, true}, {200, false}, {400, false}, {100, true}}, 400);
  EXPECT_EQ(c.episodes, 4);
  EXPECT_EQ(c.events, 2);
  ASSERT_EQ(c.distance_m, (std::vector<double>{0, 100, 300}));
  EXPECT_DOUBLE_EQ(c.survival[1], 0.75);
  EXPECT_DOUBLE_EQ(c.survival[2], 0.375);
  EXPECT_DOUBLE_EQ(c.restricted_mean_m, 287.5);
  EXPECT_DOUBLE_EQ(c.median_m, 300);
  EXPECT_DOUBLE_EQ(c.plain_mean_m, 250);
  EXPECT_DOUBLE_EQ(c.survival_at(99), 1.0);
  EXPECT_DOUBLE_EQ(c.survival_at(150), 0.75);
  EXPECT_DOUBLE_EQ(c.survival_at(1000), 0.375);
}

TEST(Survival, WithoutCensoringTheRestrictedMeanIsThePlainMean) {
  const auto c = kaplan_meier({{100, true}, {300, true}, {500, true}, {700, true}}, 1000);
  EXPECT_DOUBLE_EQ(c.restricted_mean_m, 400);
  EXPECT_DOUBLE_EQ(c.plain_mean_m, 400);
  EXPECT_DOUBLE_EQ(c.survival.back(), 0.0);
  EXPECT_DOUBLE_EQ(c.median_m, 300);  // S drops to 1/2 at the second event
}

TEST(Survival, TiesCountEventsBeforeCensoringsAndTheHorizonCuts) {
  // Two events and one censoring at 200 among 4: S(200) = 1 - 2/4; the censored one at 200 was
  // at risk there. Horizon 300: 200*1 + 100*0.5 = 250.
  const auto c = kaplan_meier({{200, false}, {200, true}, {200, true}, {900, false}}, 300);
  EXPECT_DOUBLE_EQ(c.survival_at(200), 0.5);
  EXPECT_DOUBLE_EQ(c.restricted_mean_m, 250);
  EXPECT_DOUBLE_EQ(c.horizon_m, 300);
  // No episode with an intervention: the curve stays at 1 and the mean is the horizon.
  const auto none = kaplan_meier({{1000, false}, {1000, false}}, 1000);
  EXPECT_EQ(none.events, 0);
  EXPECT_DOUBLE_EQ(none.restricted_mean_m, 1000);
  EXPECT_DOUBLE_EQ(none.median_m, -1);
  // Horizon 0 takes the longest distance observed; empty input is all zeros.
  EXPECT_DOUBLE_EQ(kaplan_meier({{50, true}, {80, false}}, 0).horizon_m, 80);
  EXPECT_EQ(kaplan_meier({}, 0).episodes, 0);
  EXPECT_DOUBLE_EQ(kaplan_meier({}, 0).restricted_mean_m, 0);
}

TEST(Survival, ObservationsComeFromTheEpisodeMetricsAndOldOnesAreLeftOut) {
  EpisodeMetrics with, without, old;
  with.distance_m = 1000;
  with.interventions = 3;
  with.first_intervention_m = 420;
  without.distance_m = 980;
  old.distance_m = 1000;
  old.interventions = 1;  // written before first_intervention_m existed
  int unknown = 0;
  const auto obs = survival_observations({with, without, old}, &unknown);
  ASSERT_EQ(obs.size(), 2u);
  EXPECT_TRUE(obs[0].event);
  EXPECT_DOUBLE_EQ(obs[0].distance_m, 420);
  EXPECT_FALSE(obs[1].event);
  EXPECT_DOUBLE_EQ(obs[1].distance_m, 980);
  EXPECT_EQ(unknown, 1);
  // The field survives the JSON of stats.json and results files, and is absent when none.
  EXPECT_DOUBLE_EQ(metrics_from_json(metrics_to_json(with)).first_intervention_m, 420);
  EXPECT_FALSE(metrics_to_json(without).contains("first_intervention_m"));
  EXPECT_LT(metrics_from_json(metrics_to_json(without)).first_intervention_m, 0);
  Problems p;
  auto j = metrics_to_json(without);
  j["first_intervention_m"] = 10.0;  // claims one where none happened
  metrics_from_json_checked(j, "e", p);
  EXPECT_FALSE(p.empty());
}

// `n` episodes of 1 km whose Driving Score is 1 for the first `good` and 0 for the rest
// (route completion always 1).
std::vector<ScoredEpisode> scored(int n, int good) {
  std::vector<ScoredEpisode> out;
  for (int i = 0; i < n; ++i) {
    ScoredEpisode e;
    e.ok = true;
    e.length_m = 1000;
    e.metrics.distance_m = 1000;
    e.metrics.elapsed_s = 100;
    e.metrics.steps = 1000;
    e.metrics.episodes = 1;
    e.metrics.sum_route_completion = 1;
    if (i >= good) {
      e.metrics.interventions = 1;
      e.metrics.first_intervention_m = 500;
    }
    e.score = {1.0, i < good ? 1.0 : 0.0, i < good ? 1.0 : 0.0};
    out.push_back(e);
  }
  return out;
}

TEST(Bootstrap, TheDrivingScoreIntervalMatchesTheBinomialSpread) {
  // A mean of 400 Bernoulli(0.5) scores: standard error sqrt(0.25 / 400) = 0.025, so the 95 %
  // percentile interval is about 0.5 ± 1.96 * 0.025 = [0.451, 0.549].
  const auto iv = bootstrap_intervals(scored(400, 200));
  ASSERT_EQ(iv.size(), std::size(kAllFigures));
  EXPECT_DOUBLE_EQ(iv[0].value, 0.5);
  EXPECT_NEAR(iv[0].low, 0.451, 0.01);
  EXPECT_NEAR(iv[0].high, 0.549, 0.01);
  // Route completion never varies: a zero-width interval.
  EXPECT_DOUBLE_EQ(iv[1].low, 1.0);
  EXPECT_DOUBLE_EQ(iv[1].high, 1.0);
  // Interventions/km: 200 interventions over 400 km = 0.5, the same spread as the score.
  EXPECT_DOUBLE_EQ(iv[3].value, 0.5);
  EXPECT_NEAR(iv[3].high - iv[3].low, 0.098, 0.015);
  // First intervention: half at 500 m, half censored at 1000 m (the horizon): 750 m.
  EXPECT_DOUBLE_EQ(iv[5].value, 750);
  EXPECT_LT(iv[5].low, 750);
  EXPECT_GT(iv[5].high, 750);
}

TEST(Bootstrap, TheSameInputsAndSeedGiveTheSameBitsAndAnotherSeedDiffers) {
  // Scores all different, so that the percentiles move with the draws.
  auto eps = scored(40, 17);
  for (std::size_t i = 0; i < eps.size(); ++i) eps[i].score.driving_score = 0.0001 * i * i;
  const auto a = bootstrap_intervals(eps);
  const auto b = bootstrap_intervals(eps);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(std::memcmp(&a[k], &b[k], sizeof a[k]), 0) << k;
  }
  BootstrapSpec other;
  other.seed = 17;
  const auto c = bootstrap_intervals(eps, other);
  EXPECT_TRUE(c[0].low != a[0].low || c[0].high != a[0].high);
}

TEST(Bootstrap, APairThatDiffersClearlyIsToldApartAndOneThatCannotIsNot) {
  // Same 60 episodes: A is perfect on 55, B on 20 (clearly different); C is perfect on 19 of
  // B's 20 (one episode apart: cannot be told apart).
  const auto a = scored(60, 55), b = scored(60, 20), c = scored(60, 19);
  const Interval ab = paired_difference(a, b, Figure::kDrivingScore);
  EXPECT_NEAR(ab.value, 35.0 / 60, 1e-12);
  EXPECT_GT(ab.low, 0);
  const Interval bc = paired_difference(b, c, Figure::kDrivingScore);
  EXPECT_NEAR(bc.value, 1.0 / 60, 1e-12);
  EXPECT_LE(bc.low, 0);
  EXPECT_GE(bc.high, 0);
  const auto r = rank_ranges({a, b, c});
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].best, 1);
  EXPECT_EQ(r[0].worst, 1);
  EXPECT_EQ(r[1].best, 2);
  EXPECT_EQ(r[1].worst, 3);
  EXPECT_EQ(r[2].best, 2);
  EXPECT_EQ(r[2].worst, 3);
  // Interventions/km: lower is better, so A (5 int) ranks first there too.
  const auto ri = rank_ranges({a, b, c}, Figure::kInterventionsPerKm);
  EXPECT_EQ(ri[0].best, 1);
  EXPECT_EQ(ri[0].worst, 1);
  EXPECT_EQ(ri[1].best, 2);
  EXPECT_THROW(paired_difference(a, scored(59, 20), Figure::kDrivingScore), std::exception);
}

}  // namespace
}  // namespace alvinn::drive
