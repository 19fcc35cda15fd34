// The episode runner's step API on real SUMO, as a caller without a policy object (the
// Python environment) drives it: the observation and the expert's label each step, a bare
// curvature as the action, the verdict, the end and the metrics.
#include "drive/episodes/episode_runner.h"

#include <gtest/gtest.h>

#include "drive/episodes/run_episode.h"
#include "drive/world/network_build.h"
#include "drive/world/world.h"
#include "tests/drive/test_util.h"

namespace alvinn::drive {
namespace {

using testing::ScratchDir;

TEST(EpisodeRunner, SteppedByHandWithTheExpertsLabelDrivesLikeTheExpert) {
  ScratchDir dir("runner-by-hand");
  const Scenario s = convert_network(materialize_builtin("oval", dir.file("b")), dir.file("net"));
  EpisodeOptions opt;
  opt.seed = 4;
  opt.length_m = 300;
  opt.keep_trajectory = true;

  EpisodeResult by_hand;
  std::int64_t steps = 0;
  {
    EpisodeRunner runner(s, opt);  // one World per process: closed before the second run
    runner.begin();
    EXPECT_GT(runner.route_length_m(), 300.0);
    double last_time = -1;
    while (!runner.done()) {
      const Sensed& in = runner.sense();
      EXPECT_EQ(in.step, steps);
      EXPECT_GT(in.observation.time_s, last_time);
      EXPECT_TRUE(in.observation.frame.empty());  // no camera asked for
      last_time = in.observation.time_s;
      // The caller acts with a plain curvature: the expert's own label for this state.
      runner.act(in.expert_curvature_per_m);
      runner.advance();
      const Assessment& verdict = runner.judge();
      EXPECT_FALSE(verdict.intervention);
      ++steps;
    }
    EXPECT_TRUE(runner.done());
    EXPECT_EQ(runner.end_reason(), "distance");
    by_hand = runner.result();
  }
  EXPECT_EQ(by_hand.metrics.steps, steps);
  EXPECT_EQ(by_hand.metrics.expert_steps, 0);  // a bare curvature counts as the learner's
  EXPECT_GE(by_hand.metrics.distance_m, 300.0);

  // The same episode driven by the Expert policy through run_episode: the same trajectory.
  Expert expert;
  const EpisodeResult by_policy = run_episode(s, expert, opt);
  ASSERT_EQ(by_policy.trajectory.size(), by_hand.trajectory.size());
  for (std::size_t i = 0; i < by_hand.trajectory.size(); ++i) {
    ASSERT_EQ(by_policy.trajectory[i].x_m, by_hand.trajectory[i].x_m) << i;
    ASSERT_EQ(by_policy.trajectory[i].y_m, by_hand.trajectory[i].y_m) << i;
    ASSERT_EQ(by_policy.trajectory[i].curvature_per_m, by_hand.trajectory[i].curvature_per_m) << i;
  }
  EXPECT_EQ(by_policy.metrics.distance_m, by_hand.metrics.distance_m);
  EXPECT_EQ(by_policy.metrics.expert_steps, by_policy.metrics.steps);
}

// Perturbs every command by a constant and counts the resets it hears of.
class Push final : public ActionHook {
 public:
  double perturb(double curvature_per_m, double /*dt_s*/) override {
    ++calls;
    return curvature_per_m + 0.05;
  }
  void on_reset() override { ++resets; }
  int calls = 0, resets = 0;
};

TEST(EpisodeRunner, ActionHookPerturbsEveryCommandAndHearsOfEveryIntervention) {
  ScratchDir dir("runner-hook");
  const Scenario s = convert_network(materialize_builtin("oval", dir.file("b")), dir.file("net"));
  Push push;
  EpisodeOptions opt;
  opt.length_m = 400;
  opt.action_hook = &push;
  EpisodeRunner runner(s, opt);
  runner.begin();
  int interventions = 0;
  while (!runner.done()) {
    runner.sense();
    runner.act(0.0);  // straight on: the constant push steers the car off the lane
    runner.advance();
    interventions += runner.judge().intervention;
  }
  EXPECT_EQ(push.calls, runner.metrics().steps);
  EXPECT_GT(interventions, 0);
  EXPECT_EQ(push.resets, interventions);
  EXPECT_EQ(runner.metrics().interventions, interventions);
}

}  // namespace
}  // namespace alvinn::drive
