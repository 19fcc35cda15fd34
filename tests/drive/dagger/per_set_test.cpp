// Per-set aggregation of a held-out evaluation (issue 16): fake episode outcomes summed per
// scenario and per named set, never pooled across sets; turn success and route completion
// aggregated from the episodes' own counts.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/error.h"
#include "drive/dagger/dagger_steps.h"

namespace alvinn::drive {
namespace {

EpisodeOutcome outcome(int index, double km, int interventions, int turns, int missed,
                       double completion) {
  EpisodeOutcome o;
  o.index = index;
  o.seed = 1000 + static_cast<std::uint64_t>(index);
  o.ok = true;
  EpisodeMetrics& m = o.result.metrics;
  m.distance_m = km * 1000;
  m.elapsed_s = km * 100;  // 10 m/s
  m.interventions = interventions;
  m.missed_turns = missed;
  m.junction_turns = turns;
  m.missed_junction_turns = missed;
  m.episodes = 1;
  m.sum_route_completion = completion;
  m.steps = 10;
  return o;
}

// Three scenarios, two episodes each: "a" and "b" in set "seeds", "c" in set "family".
EvalSet three_scenarios() {
  EvalSet set;
  set.episodes = 2;
  for (const char* n : {"a", "b", "c"}) {
    Scenario s;
    s.name = n;
    set.scenarios.push_back(s);
  }
  set.set_of = {"seeds", "seeds", "family"};
  return set;
}

TEST(PerSet, EachSetSumsOnlyItsOwnScenarios) {
  const EvalSet set = three_scenarios();
  // Out of order, as worker processes finish.
  const std::vector<EpisodeOutcome> outcomes = {
      outcome(5, 1.0, 4, 2, 1, 0.5), outcome(0, 1.0, 0, 3, 0, 1.0), outcome(1, 1.0, 1, 1, 0, 1.0),
      outcome(2, 2.0, 0, 4, 0, 1.0), outcome(3, 2.0, 0, 0, 0, 1.0), outcome(4, 1.0, 0, 2, 0, 1.0)};
  const EvalSummary e = summarise_evaluation(set, outcomes, "m.alv", "test");
  EXPECT_EQ(e.policy, "m.alv");
  ASSERT_EQ(e.scenarios.size(), 3u);
  EXPECT_EQ(e.scenarios[0].set, "seeds");
  EXPECT_EQ(e.scenarios[2].set, "family");
  EXPECT_EQ(e.scenarios[0].episodes.size(), 2u);
  EXPECT_EQ(e.scenarios[2].total.interventions, 4);

  const std::vector<SetEval> sets = per_set(e);
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets[0].name, "seeds");
  EXPECT_EQ(sets[0].scenarios, (std::vector<std::string>{"a", "b"}));
  EXPECT_DOUBLE_EQ(sets[0].total.km(), 6.0);
  EXPECT_EQ(sets[0].total.interventions, 1);
  EXPECT_DOUBLE_EQ(sets[0].total.interventions_per_km(), 1.0 / 6.0);
  EXPECT_EQ(sets[0].total.junction_turns, 8);
  EXPECT_DOUBLE_EQ(sets[0].total.turn_success(), 1.0);
  EXPECT_DOUBLE_EQ(sets[0].total.route_completion(), 1.0);

  EXPECT_EQ(sets[1].name, "family");
  EXPECT_DOUBLE_EQ(sets[1].total.km(), 2.0);
  EXPECT_EQ(sets[1].total.interventions, 4);
  EXPECT_DOUBLE_EQ(sets[1].total.interventions_per_km(), 2.0);
  EXPECT_EQ(sets[1].total.junction_turns, 4);
  EXPECT_DOUBLE_EQ(sets[1].total.turn_success(), 0.75);
  EXPECT_DOUBLE_EQ(sets[1].total.route_completion(), 0.75);
  EXPECT_DOUBLE_EQ(sets[1].total.autonomy_pct(), (1 - 4 * 6.0 / 200.0) * 100);

  // The pooled total is still there (best-iteration choice is on validation), and differs.
  EXPECT_EQ(e.total.interventions, 5);
  EXPECT_NE(e.total.interventions_per_km(), sets[0].total.interventions_per_km());
}

TEST(PerSet, ValidationHasOneUnnamedSetAndNoTurnsMeansNoTurnSuccess) {
  EvalSet set = three_scenarios();
  set.set_of.clear();
  std::vector<EpisodeOutcome> outcomes;
  for (int i = 0; i < 6; ++i) outcomes.push_back(outcome(i, 1.0, 0, 0, 0, 1.0));
  const auto sets = per_set(summarise_evaluation(set, outcomes, "expert", "test"));
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].name, "");
  EXPECT_EQ(sets[0].scenarios.size(), 3u);
  EXPECT_EQ(sets[0].total.junction_turns, 0);
  EXPECT_EQ(sets[0].total.episodes, 6);
}

TEST(PerSet, AFailedOrForeignOutcomeIsAnError) {
  const EvalSet set = three_scenarios();
  std::vector<EpisodeOutcome> outcomes = {outcome(0, 1, 0, 0, 0, 1)};
  outcomes[0].ok = false;
  outcomes[0].failures = {"killed by signal 9 (Killed)"};
  try {
    summarise_evaluation(set, outcomes, "m.alv", "DAgger held-out");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("DAgger held-out"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("killed by signal 9"), std::string::npos) << e.what();
  }
  EXPECT_THROW(summarise_evaluation(set, {outcome(6, 1, 0, 0, 0, 1)}, "m.alv", "x"), Error);
}

}  // namespace
}  // namespace alvinn::drive
