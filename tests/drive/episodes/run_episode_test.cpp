// Closed-loop episodes on real SUMO: the expert on every built-in scenario, noise and
// interventions, sign conventions, determinism and bad routes.
#include "drive/episodes/run_episode.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/error.h"
#include "drive/world/network_build.h"
#include "drive/world/world.h"
#include "tests/drive/test_util.h"

namespace alvinn::drive {
namespace {

using testing::ScratchDir;

Scenario built(const std::string& name, const ScratchDir& dir) {
  return convert_network(materialize_builtin(name, dir.file("b")), dir.file("net"));
}

class BuiltinScenario : public ::testing::TestWithParam<std::string> {};

// Acceptance: the expert drives >= 2 km of every built-in scenario with its traffic,
// without an intervention or a collision.
TEST_P(BuiltinScenario, ExpertDrivesTwoKilometresCleanly) {
  ScratchDir dir("expert-" + GetParam());
  const Scenario s = built(GetParam(), dir);
  Expert expert;
  EpisodeOptions opt;
  opt.seed = 7;
  opt.length_m = 2000;
  const EpisodeResult r = run_episode(s, expert, opt);
  EXPECT_GE(r.metrics.distance_m, 2000);
  EXPECT_EQ(r.end_reason, "distance");
  EXPECT_EQ(r.metrics.interventions, 0);
  EXPECT_EQ(r.metrics.collisions, 0);
  EXPECT_EQ(r.metrics.lane_departures, 0);
  EXPECT_LT(r.metrics.max_abs_offset_m, 0.5);
  EXPECT_NEAR(r.metrics.autonomy_pct(), 100.0, 1e-12);
  EXPECT_GE(r.metrics.mean_traffic_vehicles(), 0.8 * s.traffic_vehicles);  // traffic was there
  EXPECT_EQ(r.metrics.expert_steps, r.metrics.steps);
}

INSTANTIATE_TEST_SUITE_P(Drive, BuiltinScenario, ::testing::Values("oval", "country", "boulevard"));

// Steers a constant curvature: tells the sign conventions apart.
class ConstantPolicy : public Policy {
 public:
  explicit ConstantPolicy(double k) : k_(k) {}
  Action act(const Observation&, const PolicyContext&) override {
    return {k_, {}, Driver::kLearner};
  }
  std::string name() const override { return "constant"; }

 private:
  double k_;
};

TEST(Episode, PositiveCurvatureDriftsLeftOfCentreOnAStraightRoad) {
  ScratchDir dir("signs");
  const Scenario s =
      convert_network(load_scenario(testing::write_straight_scenario(dir)), dir.file("net"));
  for (const double k : {0.0004, -0.0004}) {  // ~0.7 m drift over 60 m: no intervention
    ConstantPolicy p(k);
    EpisodeOptions opt;
    opt.length_m = 60;
    double last_offset = 0, last_heading_err = 0, first_y = 0, last_y = 0;
    opt.observer = [&](const StepRecord& r) {
      if (r.step == 0) first_y = r.ego.y;
      last_y = r.ego.y;
      last_offset = r.lateral_offset_m;
      last_heading_err = r.heading_error_rad;
      EXPECT_EQ(r.who, Driver::kLearner);
      EXPECT_NEAR(r.driver_curvature_per_m, k, 1e-12);
    };
    const EpisodeResult res = run_episode(s, p, opt);
    EXPECT_EQ(res.metrics.interventions, 0);
    // The road runs in +x, so left is +y.
    EXPECT_GT(k * (last_y - first_y), 0);
    EXPECT_GT(k * last_offset, 0) << "k=" << k;
    EXPECT_GT(k * last_heading_err, 0);
  }
}

TEST(Episode, NoisyExpertIsInterruptedResetOnTheCentreAndScoredByTheFormula) {
  ScratchDir dir("noisy");
  const Scenario s = built("oval", dir);
  Expert expert;
  EpisodeOptions opt;
  opt.seed = 3;
  opt.length_m = 800;
  SteeringNoise noise(0.08, 1.0, opt.seed);
  opt.action_hook = &noise;
  opt.keep_trajectory = true;
  int interventions_seen = 0;
  bool reset_checked = false;
  bool expect_reset = false;
  opt.observer = [&](const StepRecord& r) {
    if (expect_reset) {
      // The step after an intervention starts on the lane centre, heading along the lane.
      EXPECT_LT(std::abs(r.lateral_offset_m), 0.05);
      EXPECT_LT(std::abs(r.heading_error_rad), 0.05);
      reset_checked = true;
    }
    expect_reset = r.intervention;
    interventions_seen += r.intervention;
  };
  const EpisodeResult res = run_episode(s, expert, opt);
  const EpisodeMetrics& m = res.metrics;
  EXPECT_GT(m.interventions, 2);
  EXPECT_EQ(m.interventions, interventions_seen);
  EXPECT_TRUE(reset_checked);
  EXPECT_NEAR(m.autonomy_pct(), (1.0 - m.interventions * 6.0 / m.elapsed_s) * 100.0, 1e-9);
  EXPECT_NEAR(m.interventions_per_km(), m.interventions / (m.distance_m / 1000), 1e-9);
  EXPECT_GT(m.max_abs_offset_m, 1.0);
  EXPECT_LT(m.autonomy_pct(), 100.0);
}

TEST(Episode, SameSeedSameTrajectoryOtherSeedOtherTraffic) {
  ScratchDir dir("determinism");
  const Scenario s = built("boulevard", dir);
  auto run = [&](std::uint64_t seed) {
    Expert expert;
    EpisodeOptions opt;
    opt.seed = seed;
    opt.length_m = 400;
    SteeringNoise noise(0.01, 1.0, seed);
    opt.action_hook = &noise;
    opt.keep_trajectory = true;
    return run_episode(s, expert, opt);
  };
  const EpisodeResult a = run(5), b = run(5), c = run(6);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t i = 0; i < a.trajectory.size(); ++i) {
    ASSERT_EQ(a.trajectory[i].x_m, b.trajectory[i].x_m) << i;
    ASSERT_EQ(a.trajectory[i].y_m, b.trajectory[i].y_m) << i;
    ASSERT_EQ(a.trajectory[i].speed_mps, b.trajectory[i].speed_mps) << i;
  }
  EXPECT_EQ(a.metrics.sum_traffic_vehicles, b.metrics.sum_traffic_vehicles);
  bool differs = a.trajectory.size() != c.trajectory.size();
  for (std::size_t i = 0; !differs && i < a.trajectory.size(); ++i) {
    differs = a.trajectory[i].y_m != c.trajectory[i].y_m ||
              a.trajectory[i].speed_mps != c.trajectory[i].speed_mps;
  }
  EXPECT_TRUE(differs);
}

TEST(Episode, NonexistentEgoRouteEdgeIsAnErrorNamingTheScenario) {
  ScratchDir dir("badroute");
  std::string toml = testing::write_straight_scenario(dir);
  const Scenario ok = convert_network(load_scenario(toml), dir.file("net"));
  Scenario bad = ok;
  bad.ego_route = {"fwd", "nosuchedge"};
  Expert expert;
  try {
    run_episode(bad, expert, {});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("straight.toml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nosuchedge"), std::string::npos) << e.what();
  }
}

TEST(Episode, BetaMixtureDrivesWithTheExpertAtRateBeta) {
  ScratchDir dir("mixture");
  const Scenario s = built("oval", dir);
  Expert expert;
  ConstantPolicy learner(0.0);
  BetaMixture mix(expert, learner, 0.7, 11);
  EpisodeOptions opt;
  opt.length_m = 300;
  int expert_steps = 0, steps = 0;
  opt.observer = [&](const StepRecord& r) {
    ++steps;
    expert_steps += r.who == Driver::kExpert;
    // The label is always the expert's, whoever drove.
    EXPECT_NEAR(r.expert_curvature_per_m, mix.last_expert_curvature(), 1e-12);
  };
  const EpisodeResult r = run_episode(s, mix, opt);
  EXPECT_EQ(r.metrics.expert_steps, expert_steps);
  EXPECT_NEAR(static_cast<double>(expert_steps) / steps, 0.7, 0.08);
}

}  // namespace
}  // namespace alvinn::drive
