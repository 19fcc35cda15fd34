// Episode endings and infractions on real SUMO (issue 15, items 5 and 6): an ego boxed in
// behind a stopped vehicle ends `stuck` with the reason and never reports 100 % autonomy;
// a red light run through a small signalled network is counted; a missed turn is counted
// and stops route completion; stats.json carries the new fields; the HUD names the driver.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "datasets/video_composer.h"
#include "drive/drivers/expert.h"
#include "drive/episodes/episode_factory.h"
#include "drive/episodes/run_episode.h"
#include "drive/episodes/stats.h"
#include "drive/world/network_build.h"
#include "drive/world/world.h"
#include "tests/drive/test_util.h"

namespace alvinn::drive {
namespace {

using testing::ScratchDir;
using testing::write_text;

// A 1 km one-lane road ("fwd") with a vehicle parked for good 150 m along it, in front of
// the ego; `extra` TOML goes into [episode].
Scenario boxed_in(const ScratchDir& dir, const std::string& extra) {
  write_text(dir.file("road.nod.xml"),
             "<nodes><node id=\"a\" x=\"0\" y=\"0\"/><node id=\"b\" x=\"1000\" y=\"0\"/></nodes>\n");
  write_text(dir.file("road.edg.xml"),
             "<edges><edge id=\"fwd\" from=\"a\" to=\"b\" numLanes=\"1\" speed=\"20\"/></edges>\n");
  write_text(dir.file("blocker.rou.xml"),
             "<routes><vehicle id=\"blocker\" depart=\"0\" departPos=\"150\" departSpeed=\"0\">"
             "<route edges=\"fwd\"/><stop lane=\"fwd_0\" endPos=\"155\" duration=\"100000\"/>"
             "</vehicle></routes>\n");
  write_text(dir.file("boxed.toml"),
             "name = \"boxed\"\n[network]\nnodes = \"road.nod.xml\"\nedges = \"road.edg.xml\"\n"
             "[traffic]\nvehicles = 0\nroutes = [\"blocker.rou.xml\"]\n[ego]\nroute = [\"fwd\"]\n"
             "target_speed_mps = 10\n[episode]\nlength_m = 300\n" + extra);
  return convert_network(load_scenario(dir.file("boxed.toml")), dir.file("net"));
}

TEST(Stuck, BoxedInEgoEndsStuckWithTheReason) {
  ScratchDir dir("stuck");
  const Scenario s = boxed_in(dir, "stuck_s = 8\n");
  EXPECT_DOUBLE_EQ(s.stuck_s, 8);
  Expert expert;
  EpisodeOptions opt;
  opt.seed = 3;
  const EpisodeResult r = run_episode(s, expert, opt);
  EXPECT_EQ(r.end_reason, "stuck");
  EXPECT_NE(r.end_detail.find("has not moved"), std::string::npos) << r.end_detail;
  EXPECT_NE(r.end_detail.find("'blocker'"), std::string::npos) << r.end_detail;
  const EpisodeMetrics& m = r.metrics;
  EXPECT_EQ(m.stuck_episodes, 1);
  EXPECT_EQ(m.unfinished_episodes, 1);
  EXPECT_EQ(m.episodes, 1);
  EXPECT_EQ(m.interventions, 0);
  EXPECT_LT(m.distance_m, 150);
  EXPECT_GE(m.unfinished_charged_s, 8.0);
  // Not 100 %: the time it stood still is the safety driver's.
  EXPECT_NEAR(m.pilotnet_autonomy_pct(), 100.0, 1e-12);
  EXPECT_LT(m.autonomy_pct(), 100.0 - 100.0 * 8.0 / m.elapsed_s + 1e-9);
  EXPECT_NEAR(m.route_completion(), m.distance_m / 300.0, 1e-12);
  EXPECT_LT(m.route_completion(), 0.5);
  // The elapsed time: driving up to the blocker, then 8 s without moving 0.5 m.
  EXPECT_LT(m.elapsed_s, 60);
}

TEST(Stuck, WithoutStuckDetectionTheTimeLimitEndsItAndAutonomyIsStillNot100) {
  ScratchDir dir("stuck-off");
  const Scenario s = boxed_in(dir, "stuck_s = 60\n");
  Expert expert;
  EpisodeOptions opt;
  opt.stuck_s = 0;  // never: the episode runs into its time limit (300/2 + 120 s)
  const EpisodeResult r = run_episode(s, expert, opt);
  EXPECT_EQ(r.end_reason, "time_limit");
  EXPECT_NE(r.end_detail.find("time limit"), std::string::npos) << r.end_detail;
  EXPECT_EQ(r.metrics.stuck_episodes, 0);
  EXPECT_EQ(r.metrics.unfinished_episodes, 1);
  EXPECT_NEAR(r.metrics.pilotnet_autonomy_pct(), 100.0, 1e-12);
  EXPECT_LT(r.metrics.autonomy_pct(), 50.0);  // it stood still most of the 270 s
  EXPECT_LT(r.metrics.route_completion(), 0.5);
}

TEST(Stuck, StatsJsonCarriesEndingsAndInfractions) {
  ScratchDir dir("stuck-json");
  const Scenario s = boxed_in(dir, "stuck_s = 8\n");
  Expert expert;
  EpisodeOutcome o;
  o.ok = true;
  o.attempts = 1;
  o.result = run_episode(s, expert, EpisodeOptions{});
  const nlohmann::json j = nlohmann::json::parse(run_stats_json("boxed", "expert", 1, 1, {o}));
  const auto& e = j.at("episodes").at(0);
  EXPECT_EQ(e.at("end_reason"), "stuck");
  EXPECT_NE(e.at("end_detail").get<std::string>().find("blocker"), std::string::npos);
  EXPECT_TRUE(e.at("infractions").is_array());
  for (const char* key : {"red_lights", "yield_failures", "missed_turns", "off_road", "off_road_m",
                          "collisions_vehicle", "route_completion", "stuck_episodes",
                          "unfinished_episodes", "pilotnet_autonomy_pct", "unfinished_charged_s"}) {
    EXPECT_TRUE(e.at("metrics").contains(key)) << key;
    EXPECT_TRUE(j.at("aggregate").contains(key)) << key;
  }
  EXPECT_EQ(j.at("aggregate").at("stuck_episodes"), 1);
  EXPECT_LT(j.at("aggregate").at("autonomy_pct").get<double>(), 100.0);
  // The JSON reads back to the same metrics, bit for bit.
  const EpisodeMetrics back = metrics_from_json(e.at("metrics"));
  EXPECT_TRUE(same_metrics(back, o.result.metrics));
  EXPECT_TRUE(same_infractions(back, o.result.metrics));
  // The worker wire format keeps the reason and the infractions.
  const EpisodeResult wire = episode_result_from_json(episode_result_to_json(o.result));
  EXPECT_EQ(wire.end_detail, o.result.end_detail);
  EXPECT_EQ(wire.infractions, o.result.infractions);
}

// A straight road through a signalled junction "j" at x = 200: edges "in" (a -> j) and
// "out" (j -> b). Its one connection is green for `green_s` [s] of SUMO time, then red.
Scenario signalled(const ScratchDir& dir, double green_s) {
  write_text(dir.file("tl.nod.xml"),
             "<nodes><node id=\"a\" x=\"0\" y=\"0\"/><node id=\"j\" x=\"200\" y=\"0\" "
             "type=\"traffic_light\"/><node id=\"b\" x=\"500\" y=\"0\"/></nodes>\n");
  write_text(dir.file("tl.edg.xml"),
             "<edges><edge id=\"in\" from=\"a\" to=\"j\" numLanes=\"1\" speed=\"20\"/>"
             "<edge id=\"out\" from=\"j\" to=\"b\" numLanes=\"1\" speed=\"20\"/></edges>\n");
  char tll[256];
  std::snprintf(tll, sizeof tll,
                "<tlLogics><tlLogic id=\"j\" type=\"static\" programID=\"0\" offset=\"0\">"
                "<phase duration=\"%.1f\" state=\"G\"/><phase duration=\"100000\" state=\"r\"/>"
                "</tlLogic></tlLogics>\n",
                green_s);
  write_text(dir.file("tl.tll.xml"), tll);
  const std::string cmd = "netconvert --no-warnings -n " + dir.file("tl.nod.xml") + " -e " +
                          dir.file("tl.edg.xml") + " --tllogic-files " + dir.file("tl.tll.xml") +
                          " -o " + dir.file("tl.net.xml") + " > " + dir.file("netconvert.log") +
                          " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << testing::read_text(dir.file("netconvert.log"));
  write_text(dir.file("tl.toml"),
             "name = \"signalled\"\n[network]\nnet = \"tl.net.xml\"\n[traffic]\nvehicles = 0\n"
             "[ego]\nroute = [\"in\", \"out\"]\ntarget_speed_mps = 10\n[episode]\n"
             "length_m = 320\n");
  return convert_network(load_scenario(dir.file("tl.toml")), dir.file("net"));
}

TEST(RedLight, RunningARedLightIsCountedAndAGreenOneIsNot) {
  // First on green for good: when (SUMO time) does the front cross the stop line?
  double cross_t = -1;
  {
    ScratchDir dir("green");
    const Scenario s = signalled(dir, 100000);
    Expert expert;
    EpisodeOptions opt;
    double stop_x = 0, judged_t = 0;
    const double front = VehicleParams{}.front_offset_m();
    opt.observer = [&](const StepRecord& r) {
      if (stop_x == 0) {
        for (const auto& l : r.world->road_network().lanes)
          if (l.id == "in_0") stop_x = l.shape.back().x;
      }
      // r.ego is the pose before this step; the step before ended where it starts.
      if (cross_t < 0 && r.step > 0 && r.ego.x + front * std::cos(r.ego.heading_rad) >= stop_x)
        cross_t = judged_t;
      judged_t = r.world->time_s();
    };
    const EpisodeResult r = run_episode(s, expert, opt);
    EXPECT_EQ(r.metrics.red_lights, 0);
    EXPECT_EQ(r.metrics.yield_failures, 0);
    EXPECT_GT(stop_x, 150);
    ASSERT_GT(cross_t, 5);
  }
  // Then the light turns red 0.3 s before that instant: about 3 m before the line at 10 m/s,
  // too late for any brakes, so the car runs it.
  ScratchDir dir("red");
  const Scenario s = signalled(dir, std::round((cross_t - 0.3) * 10) / 10);
  Expert expert;
  const EpisodeResult r = run_episode(s, expert, EpisodeOptions{});
  EXPECT_EQ(r.metrics.red_lights, 1);
  ASSERT_FALSE(r.infractions.empty());
  EXPECT_NE(r.infractions.front().find("red light (r) at 'in_0' -> 'out_0'"), std::string::npos)
      << r.infractions.front();
  EXPECT_EQ(r.end_reason, "distance");
  EXPECT_DOUBLE_EQ(r.metrics.route_completion(), 1.0);  // a red light is a penalty, not an end
}

// A road that turns 20 degrees left at junction "j": "in" (a -> j), "up" (j -> b). (Today's
// expert leaves a 45-degree junction turn by more than 1 m: issue 15, item 3.)
Scenario turning(const ScratchDir& dir) {
  write_text(dir.file("turn.nod.xml"),
             "<nodes><node id=\"a\" x=\"0\" y=\"0\"/><node id=\"j\" x=\"150\" y=\"0\"/>"
             "<node id=\"b\" x=\"290.95\" y=\"51.30\"/></nodes>\n");
  write_text(dir.file("turn.edg.xml"),
             "<edges><edge id=\"in\" from=\"a\" to=\"j\" numLanes=\"1\" speed=\"20\"/>"
             "<edge id=\"up\" from=\"j\" to=\"b\" numLanes=\"1\" speed=\"20\"/></edges>\n");
  write_text(dir.file("turn.toml"),
             "name = \"turn\"\n[network]\nnodes = \"turn.nod.xml\"\nedges = \"turn.edg.xml\"\n"
             "[traffic]\nvehicles = 0\n[ego]\nroute = [\"in\", \"up\"]\ntarget_speed_mps = 6\n"
             "[episode]\nlength_m = 250\n");
  return convert_network(load_scenario(dir.file("turn.toml")), dir.file("net"));
}

TEST(MissedTurn, DrivingStraightThroughATurnIsAMissedTurnAndEndsRouteCompletionThere) {
  ScratchDir dir("turn");
  const Scenario s = turning(dir);
  EpisodeResult r;
  {
    EpisodeOptions opt;
    EpisodeRunner runner(s, opt);  // one World per process: closed at the end of this block
    runner.begin();
    while (!runner.done()) {
      runner.sense();
      runner.act(0.0);  // straight on, whatever the road does
      runner.advance();
      runner.judge();
    }
    r = runner.result();
  }
  const EpisodeMetrics& m = r.metrics;
  EXPECT_EQ(m.missed_turns, 1);
  EXPECT_GE(m.interventions, 1);
  EXPECT_EQ(r.end_reason, "distance");
  // Completion counts up to the junction (~150 m of 250), not the distance driven after it.
  EXPECT_GT(m.route_completion(), 0.5);
  EXPECT_LT(m.route_completion(), 0.7);
  EXPECT_GE(m.distance_m, 250);
  bool named = false;
  for (const auto& line : r.infractions) named = named || line.find("missed turn") != std::string::npos;
  EXPECT_TRUE(named);

  // The expert takes the turn: nothing missed, the whole route completed.
  Expert expert;
  const EpisodeResult e = run_episode(s, expert, EpisodeOptions{});
  EXPECT_EQ(e.metrics.missed_turns, 0);
  EXPECT_EQ(e.metrics.interventions, 0);
  EXPECT_DOUBLE_EQ(e.metrics.route_completion(), 1.0);
  EXPECT_EQ(e.metrics.off_road, 0);
}

TEST(HudLabel, NamesTheExpertTheModelOrTheDaggerIteration) {
  EXPECT_EQ(driver_label({"", 0.0}, 0), "expert");
  EXPECT_EQ(driver_label({"/runs/x/best.alv", 0.0}, 0), "model best.alv");
  EXPECT_EQ(driver_label({"/runs/x/it2/model.alv", 0.0}, 2), "DAgger it 2  beta 0.00  model model.alv");
  EXPECT_EQ(driver_label({"m.alv", 0.5}, 1), "DAgger it 1  beta 0.50  model m.alv");
  datasets::Episode ep;
  ep.driver = "model best.alv";
  EXPECT_EQ(datasets::hud_run_label(ep), "model best.alv");
  ep.driver.clear();  // a file written before the driver attribute
  ep.dagger_iteration = 3;
  ep.beta = 0.25;
  EXPECT_EQ(datasets::hud_run_label(ep), "DAgger it 3  beta 0.25");
}

TEST(HudLabel, ThirdLineCountsTheRecordedInfractionsAndNamesTheRecentOnes) {
  datasets::Episode ep;
  ep.control_rate_hz = 10;
  for (int i = 0; i < 20; ++i) ep.time_s.push_back(0.1 * i);
  EXPECT_EQ(datasets::hud_infractions(ep, 3), "");  // none recorded (older files)
  ep.infractions.assign(20, 0);
  ep.infractions[4] = datasets::kInfractionRedLight;
  ep.infractions[12] = datasets::kInfractionMissedTurn | datasets::kInfractionCollision;
  EXPECT_EQ(datasets::hud_infractions(ep, 3), "coll 0  red 0  yield 0  missed 0  off-road 0");
  EXPECT_EQ(datasets::hud_infractions(ep, 5),
            "coll 0  red 1  yield 0  missed 0  off-road 0  RED LIGHT");
  EXPECT_EQ(datasets::hud_infractions(ep, 19), "coll 1  red 1  yield 0  missed 1  off-road 0");
  EXPECT_EQ(datasets::hud_infractions(ep, 13),
            "coll 1  red 1  yield 0  missed 1  off-road 0  COLLISION  MISSED TURN");
}

}  // namespace
}  // namespace alvinn::drive
