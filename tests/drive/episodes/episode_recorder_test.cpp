// What the episode recorder keeps for a video (drive/episodes/episode_recorder.h): road map, traffic
// boxes and the driver's output per step, on a real SUMO episode with a real camera; and
// nothing of it when not asked (training data stays as it was).
#include "drive/episodes/episode_recorder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "drive/camera/camera_source.h"
#include "drive/drivers/net_policy.h"
#include "drive/drivers/policy.h"
#include "drive/episodes/run_episode.h"
#include "drive/world/generated_networks.h"
#include "drive/world/network_build.h"
#include "drive/world/path.h"
#include "nets/model.h"
#include "tests/drive/test_util.h"

namespace alvinn::drive {
namespace {

using testing::ScratchDir;

datasets::Episode record(const Scenario& s, Policy& driver, const RecorderOptions& ro) {
  CameraSource camera;
  EpisodeRecorder recorder(ro);
  EpisodeOptions opt;
  opt.seed = 3;
  opt.length_m = 120;
  opt.camera = &camera;
  opt.observer = recorder.observer();
  run_episode(s, driver, opt);
  return recorder.episode();
}

TEST(EpisodeRecorder, KeepsMapTrafficAndDriverOutputForVideos) {
  ScratchDir dir("recorder-video");
  const Scenario s = convert_network(materialize_builtin("oval", dir.file("b")), dir.file("net"));
  Expert expert;
  NetPolicy learner(nets::make_model("mlp", nets::HeadKind::kBins, {}, {}, 1, "t"), "mlp");
  BetaMixture mix(expert, learner, 0.5, 4);
  RecorderOptions ro;
  ro.keep_map = ro.keep_traffic = ro.keep_driver_output = true;
  const datasets::Episode e = record(s, mix, ro);
  ASSERT_GT(e.steps(), 50u);
  EXPECT_TRUE(e.problems().empty()) << e.problems().front();
  // The oval's lanes (both directions, junction-internal ones too).
  EXPECT_GE(e.map.lanes(), 4u);
  EXPECT_EQ(e.map.lane_offsets.size(), e.map.lanes() + 1);
  // One box list per step, and the oval's traffic in it.
  ASSERT_EQ(e.traffic.offsets.size(), e.steps() + 1);
  EXPECT_GT(e.traffic.boxes.size() / 5, 10 * e.steps());
  // The network's distribution where it drove, zeros where the expert did.
  ASSERT_EQ(e.driver_output.size(), e.steps() * 30);
  int learner_steps = 0;
  for (size_t i = 0; i < e.steps(); ++i) {
    const float* row = e.driver_output.data() + i * 30;
    const double sum = std::accumulate(row, row + 30, 0.0);
    if (e.driver_is_expert[i]) {
      EXPECT_EQ(sum, 0.0) << "step " << i;
    } else {
      EXPECT_NEAR(sum, 1.0, 1e-5) << "step " << i;
      ++learner_steps;
    }
  }
  EXPECT_GT(learner_steps, 10);
}

TEST(EpisodeRecorder, KeepsNoneOfItByDefault) {
  ScratchDir dir("recorder-plain");
  const Scenario s = convert_network(materialize_builtin("oval", dir.file("b")), dir.file("net"));
  NetPolicy learner(nets::make_model("mlp", nets::HeadKind::kBins, {}, {}, 1, "t"), "mlp");
  const datasets::Episode e = record(s, learner, {});
  ASSERT_GT(e.steps(), 0u);
  EXPECT_EQ(e.map.lanes(), 0u);
  EXPECT_TRUE(e.traffic.offsets.empty());
  EXPECT_TRUE(e.driver_output.empty());
  EXPECT_TRUE(e.problems().empty());
}

// Passes the expert's actions through and keeps the command each observation carried.
class CommandListener final : public Policy {
 public:
  Action act(const Observation& obs, const PolicyContext& ctx) override {
    heard.push_back(obs.command);
    return expert.act(obs, ctx);
  }
  std::string name() const override { return "listener"; }
  Expert expert;
  std::vector<std::uint8_t> heard;
};

TEST(EpisodeRecorder, RecordsTheRouteCommandTheDriverHeardAndTurnsFollowIt) {
  ScratchDir dir("recorder-commands");
  GeneratedSpec spec;
  ASSERT_TRUE(parse_generated_name("grid:2", spec));
  const Scenario s = prepare_generated_scenario(spec, dir.path().string());
  CameraSource camera;
  EpisodeRecorder recorder({});
  CommandListener driver;
  EpisodeOptions opt;
  opt.seed = 2;
  opt.length_m = 900;
  opt.traffic_vehicles = 0;
  opt.camera = &camera;
  opt.observer = recorder.observer();
  run_episode(s, driver, opt);
  const datasets::Episode& e = recorder.episode();
  ASSERT_GT(e.steps(), 100u);
  ASSERT_EQ(e.commands.size(), e.steps());
  EXPECT_TRUE(e.problems().empty());
  ASSERT_EQ(driver.heard.size(), e.steps());
  EXPECT_EQ(driver.heard, e.commands);
  // Each run of one command: the car's heading over it turns the way the command says.
  int turns = 0, follow = 0;
  for (std::size_t i = 0; i < e.steps();) {
    std::size_t j = i;
    while (j < e.steps() && e.commands[j] == e.commands[i]) ++j;
    const std::uint8_t c = e.commands[i];
    if (c == datasets::kCommandFollowLane) {
      follow += static_cast<int>(j - i);
    } else if (j < e.steps()) {  // a window the episode ran to its end
      const double turn = wrap_angle(e.heading_rad[j - 1] - e.heading_rad[i]);
      if (c == datasets::kCommandLeft) {
        EXPECT_GT(turn, 0.6) << "left at step " << i;
      } else if (c == datasets::kCommandRight) {
        EXPECT_LT(turn, -0.6) << "right at step " << i;
      } else {
        EXPECT_LT(std::abs(turn), 0.5) << "straight at " << i;
      }
      turns += c != datasets::kCommandStraight;
    }
    i = j;
  }
  EXPECT_GE(turns, 1);
  EXPECT_GT(follow, 0);
}

}  // namespace
}  // namespace alvinn::drive
