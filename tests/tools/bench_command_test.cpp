// `alvinn bench` end to end on the tiny test suite: real SUMO in worker processes, the real
// camera for a network policy, the results file checked by the leaderboard reader.

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "drive/suites/suite.h"
#include "nets/arch.h"
#include "nets/model.h"
#include "nets/model_file.h"
#include "tests/tools/suite_test_util.h"
#include "tools/leaderboard/results.h"

namespace alvinn::tools::leaderboard {
namespace {

using alvinn::testing::alvinn_binary;
using alvinn::testing::read_text;
using alvinn::testing::run_shell;
using alvinn::testing::TempDir;

// The file without its "created_utc" line (the only line allowed to differ between runs).
std::string without_timestamp(const std::string& text) {
  std::string out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(pos, end - pos);
    if (line.find("\"created_utc\"") == std::string::npos) out += line + "\n";
    pos = end + 1;
  }
  return out;
}

std::string bench_cmd(const std::string& policy, const std::string& out, int workers) {
  return alvinn_binary() + " bench --quiet --suite test-tiny-v1 --policy " + policy + " --workers " +
         std::to_string(workers) + " --out " + out + " > " + out + ".log 2>&1";
}

TEST(Bench, SamePolicyTwiceGivesIdenticalFilesApartFromTimestamps) {
  TempDir dir;
  ASSERT_EQ(run_shell(bench_cmd("expert", dir / "a.json", 2)), 0) << read_text(dir / "a.json.log");
  ASSERT_EQ(run_shell(bench_cmd("expert", dir / "b.json", 2)), 0) << read_text(dir / "b.json.log");
  const std::string a = read_text(dir / "a.json"), b = read_text(dir / "b.json");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(without_timestamp(a), without_timestamp(b));

  // The file is a valid entry of its suite, and the expert drives the tiny suite cleanly.
  const Entry e = read_results(dir / "a.json", drive::resolve_suite("test-tiny-v1"));
  ASSERT_TRUE(e.accepted()) << e.problems.front();
  EXPECT_EQ(e.who.name, "expert");
  EXPECT_EQ(e.total.episodes, 2);
  EXPECT_EQ(e.total.failed_episodes, 0);
  EXPECT_GT(e.total.km, 0.25);
  EXPECT_EQ(e.total.interventions, 0);
  EXPECT_EQ(e.total.collisions, 0);
  EXPECT_NEAR(e.total.driving_score, 1.0, 1e-9);
  // No intervention: every episode censored, the mean distance to the first is the horizon.
  EXPECT_DOUBLE_EQ(e.total.first_intervention_m, 150.0);
  EXPECT_EQ(e.total.first_intervention_events, 0);
  EXPECT_EQ(e.suite_hash, drive::suite_hash(drive::resolve_suite("test-tiny-v1")));
}

// Issue 15: the v2 suite scores with CARLA's infractions; its results carry them, and the
// leaderboard reads v2 files against v2 (and v1 files against v1, above).
TEST(Bench, V2SuiteRunsAndItsResultsCarryTheInfractions) {
  TempDir dir;
  const std::string out = dir / "v2.json";
  ASSERT_EQ(run_shell(alvinn_binary() + " bench --quiet --suite test-tiny-v2 --policy expert " +
                      "--workers 2 --out " + out + " > " + out + ".log 2>&1"),
            0)
      << read_text(out + ".log");
  const drive::Suite v2 = drive::resolve_suite("test-tiny-v2");
  const Entry e = read_results(out, v2);
  ASSERT_TRUE(e.accepted()) << e.problems.front();
  EXPECT_EQ(e.suite_full_name, "test-tiny-v2");
  EXPECT_EQ(e.total.red_lights, 0);
  EXPECT_EQ(e.total.stuck_episodes, 0);
  EXPECT_NEAR(e.total.route_completion, 1.0, 1e-9);
  EXPECT_NEAR(e.total.driving_score, 1.0, 1e-9);
  const auto j = nlohmann::json::parse(read_text(out));
  for (const char* key : {"red_lights", "yield_failures", "missed_turns", "off_road", "off_road_m",
                          "stuck_episodes", "unfinished_episodes"})
    EXPECT_TRUE(j.at("aggregate").contains(key)) << key;
  EXPECT_TRUE(j.at("episodes").at(0).at("metrics").contains("route_completion"));
  // A v2 file is not a v1 entry.
  EXPECT_FALSE(read_results(out, drive::resolve_suite("test-tiny-v1")).accepted());
}

TEST(Bench, NetworkPolicyDrivesFromTheCameraAndRecordsItsModelHash) {
  TempDir dir;
  const std::string model_file = dir / "tiny-mlp.alv";
  nets::Model model =
      nets::make_model(nets::expand_architecture("mlp", "test"), nets::HeadKind::kBins,
                       nets::BinLayout{}, nets::InputSpec{}, 3, "test");
  // The last parameters are the output layer's biases: favour the hardest left bin, so the
  // network steers the tightest left curve of the bins (a 33 m circle with the default
  // layout) whatever it sees, and the safety driver must take over.
  auto p = model.net.params();
  p[p.size() - 1] = 10.0f;
  nets::save_model(model, model_file);
  ASSERT_EQ(run_shell(bench_cmd(model_file, dir / "m.json", 2)), 0)
      << read_text(dir / "m.json.log");
  const Entry e = read_results(dir / "m.json", drive::resolve_suite("test-tiny-v1"));
  ASSERT_TRUE(e.accepted()) << e.problems.front();
  EXPECT_EQ(e.who.name, "tiny-mlp");
  EXPECT_EQ(e.who.policy, "model");
  EXPECT_EQ(e.who.model_hash, file_hash(model_file));
  EXPECT_EQ(e.total.failed_episodes, 0);
  EXPECT_GT(e.total.km, 0.25);
  EXPECT_GT(e.total.interventions, 0);
  EXPECT_LT(e.total.driving_score, 1.0);
  // Issue 16, item 5: each episode's first intervention comes from the episode (the Monitor),
  // through the results file, into the board's mean distance to it.
  for (const auto& ep : e.episodes) {
    if (ep.metrics.interventions == 0) continue;
    EXPECT_GT(ep.metrics.first_intervention_m, 0.0);
    EXPECT_LE(ep.metrics.first_intervention_m, ep.metrics.distance_m);
  }
  EXPECT_GT(e.total.first_intervention_events, 0);
  EXPECT_EQ(e.total.first_intervention_unknown, 0);
  EXPECT_LT(e.total.first_intervention_m, 150.0);
  EXPECT_NE(read_text(dir / "m.json").find("\"first_intervention_m\""), std::string::npos);
}

TEST(Bench, BadModelFileFailsBeforeAnyEpisodeAndWritesNothing) {
  TempDir dir;
  alvinn::testing::write_text(dir / "junk.alv", "not a model");
  EXPECT_NE(run_shell(bench_cmd(dir / "junk.alv", dir / "x.json", 1)), 0);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.json"));
  EXPECT_NE(read_text(dir / "x.json.log").find("junk.alv"), std::string::npos);
}

// `alvinn leaderboard --verify FILES` in `dir`; the exit status, the output in *log.
int verify(const TempDir& dir, const std::string& args, std::string* log) {
  const int rc =
      run_shell(alvinn_binary() + " leaderboard --suite test-tiny-v1 --verify --workers 2 " + args +
                " --out " + (dir / "board") + " > " + (dir / "verify.log") + " 2>&1");
  *log = read_text(dir / "verify.log");
  return rc;
}

// Issue 19, item 10: the results hash is an unkeyed FNV anyone can recompute, so it proves
// nothing. `leaderboard --verify` re-runs an entry's suite (reproducible bit for bit) and
// shows whether its metrics are the ones the file claims.
TEST(LeaderboardVerify, ReRunsTheSuiteAndShowsWhetherTheMetricsMatchBitForBit) {
  TempDir dir;
  ASSERT_EQ(run_shell(bench_cmd("expert", dir / "e.json", 2)), 0) << read_text(dir / "e.json.log");
  std::string log;
  EXPECT_EQ(verify(dir, dir / "e.json", &log), 0) << log;
  EXPECT_NE(log.find("2/2 episodes match bit for bit"), std::string::npos) << log;

  // Forged: one episode drove 0.5 m further, and the results hash made right again.
  std::string text = read_text(dir / "e.json");
  auto j = nlohmann::json::parse(text);
  j["episodes"][1]["metrics"]["distance_m"] =
      j["episodes"][1]["metrics"]["distance_m"].get<double>() + 0.5;
  alvinn::testing::write_text(dir / "forged.json", alvinn::testing::rehashed_results(j.dump()));
  ASSERT_TRUE(read_results(dir / "forged.json", drive::resolve_suite("test-tiny-v1")).accepted());
  EXPECT_EQ(verify(dir, dir / "forged.json", &log), 1) << log;
  EXPECT_NE(log.find("episode 1"), std::string::npos) << log;
  EXPECT_NE(log.find("distance_m"), std::string::npos) << log;
}

// A model entry is verified with its model file, found by name and hash next to the results
// file or in --models folders; without it, the command says which file it needs and where
// it looked.
TEST(LeaderboardVerify, FindsTheModelByItsHashAndSaysWhereItLooked) {
  TempDir dir;
  const std::string model_file = dir / "tiny-mlp.alv";
  nets::save_model(nets::make_model(nets::expand_architecture("mlp", "test"), nets::HeadKind::kBins,
                                    nets::BinLayout{}, nets::InputSpec{}, 5, "test"),
                   model_file);
  ASSERT_EQ(run_shell(bench_cmd(model_file, dir / "m.json", 2)), 0)
      << read_text(dir / "m.json.log");
  std::string log;
  EXPECT_EQ(verify(dir, dir / "m.json", &log), 0) << log;
  EXPECT_NE(log.find("2/2 episodes match bit for bit"), std::string::npos) << log;

  std::filesystem::create_directories(dir / "models");
  std::filesystem::rename(model_file, dir / "models/tiny-mlp.alv");
  EXPECT_EQ(verify(dir, dir / "m.json", &log), 1) << log;
  EXPECT_NE(log.find("tiny-mlp.alv"), std::string::npos) << log;
  EXPECT_NE(log.find(file_hash(dir / "models/tiny-mlp.alv")), std::string::npos) << log;
  EXPECT_NE(log.find(dir.path().string()), std::string::npos) << "where it looked: " << log;
  EXPECT_EQ(verify(dir, dir / "m.json --models " + (dir / "models"), &log), 0) << log;
}

TEST(Bench, UnknownSuiteIsAnError) {
  TempDir dir;
  const std::string cmd = alvinn_binary() + " bench --suite standard-v7 --out " + (dir / "x.json") +
                          " > " + (dir / "log") + " 2>&1";
  EXPECT_NE(run_shell(cmd), 0);
  EXPECT_NE(read_text(dir / "log").find("standard-v7"), std::string::npos);
}

}  // namespace
}  // namespace alvinn::tools::leaderboard
