// `alvinn export --onnx` end to end, and ONNX policies driving through the real binary: an
// exported model drives like its .alv (`drive` and `bench`: the same interventions, steps and
// end reasons, distances and offsets to float rounding), and a graph that breaks the contract
// stops the command before any episode.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "nets/arch.h"
#include "nets/model.h"
#include "nets/model_file.h"
#include "nets/onnx/onnx_model.h"
#include "tests/tools/suite_test_util.h"

namespace alvinn::tools {
namespace {

using alvinn::testing::alvinn_binary;
using alvinn::testing::read_text;
using alvinn::testing::run_shell;
using alvinn::testing::TempDir;
namespace fs = std::filesystem;

// `alvinn ARGS > LOG 2>&1`; the exit status.
int alvinn(const std::string& args, const std::string& log) {
  return run_shell(alvinn_binary() + " " + args + " > " + log + " 2>&1");
}

// An untrained model whose steering depends strongly on what the camera sees (weights drawn
// three times wider than the initialisation), so that a frame fed differently shows.
std::string save_test_model(const TempDir& dir, const std::string& arch, bool per_pixel) {
  nets::InputSpec in;
  if (per_pixel) {
    in.pixel_mean.assign(960, 0.0f);
    in.pixel_scale.assign(960, 0.0f);
    for (int i = 0; i < 960; ++i) {
      in.pixel_mean[i] = 60.0f + static_cast<float>(i % 97);
      in.pixel_scale[i] = 0.01f + 0.0001f * static_cast<float>(i % 13);
    }
  }
  nets::Model m = nets::make_model(nets::expand_architecture(arch, "test"), nets::HeadKind::kBins,
                                   {}, in, 21, "test");
  for (float& p : m.net.params()) p *= 3.0f;
  const std::string file = dir / (arch + ".alv");
  nets::save_model(m, file);
  return file;
}

// Compares two JSON trees: the same keys, whole numbers, strings and flags exactly (counts of
// interventions, collisions, departures, steps, end reasons), real numbers to a relative
// `tol`; the largest relative difference of the real numbers goes into *worst.
void expect_same_json(const nlohmann::json& a, const nlohmann::json& b, double tol,
                      const std::string& where, double* worst) {
  if (a.is_number_float() || b.is_number_float()) {
    ASSERT_TRUE(a.is_number() && b.is_number()) << where;
    const double x = a.get<double>(), y = b.get<double>();
    const double rel = std::abs(x - y) / std::max({std::abs(x), std::abs(y), 1e-9});
    *worst = std::max(*worst, rel);
    EXPECT_LE(rel, tol) << where << ": " << x << " vs " << y;
    return;
  }
  ASSERT_EQ(a.type(), b.type()) << where;
  if (a.is_object()) {
    ASSERT_EQ(a.size(), b.size()) << where;
    for (const auto& [k, v] : a.items()) {
      ASSERT_TRUE(b.contains(k)) << where << "." << k;
      expect_same_json(v, b[k], tol, where + "." + k, worst);
    }
  } else if (a.is_array()) {
    ASSERT_EQ(a.size(), b.size()) << where;
    for (std::size_t i = 0; i < a.size(); ++i)
      expect_same_json(a[i], b[i], tol, where + "[" + std::to_string(i) + "]", worst);
  } else {
    EXPECT_EQ(a, b) << where;
  }
}

// OpenCV's kernels sum in other orders than alvinn's (and its sigmoid rounds otherwise), so
// a step's curvature may differ in its last float bits (~1e-9 1/m); over these tests' short
// drives of untrained networks the pose then differs by ~1e-7 m. Every count is the same; the
// real numbers agree to this relative bound (measured: up to 1e-5, in the largest offset of
// an episode, reached at an intervention). It holds for these drives only: over a whole
// bench of a trained model the paths drift by centimetres and offsets differ by percents
// (docs/ONNX.md, "An export drives like its model file"); the counts stayed equal there too.
constexpr double kSameDrivingRelTol = 1e-4;

// stats.json without the one field that names the policy file.
nlohmann::json stats_without_policy(const std::string& run) {
  nlohmann::json j = nlohmann::json::parse(read_text(run + "/stats.json"));
  j.erase("policy");
  return j;
}

TEST(ExportCommand, WritesAnOnnxFileAndReplacesOnlyOnnxFiles) {
  TempDir dir;
  const std::string alv = save_test_model(dir, "mlp", true);
  const std::string onnx = dir / "mlp.onnx";
  ASSERT_EQ(alvinn("export --onnx " + alv + " -o " + onnx, dir / "log"), 0)
      << read_text(dir / "log");
  EXPECT_NE(read_text(dir / "log").find("wrote " + onnx), std::string::npos)
      << read_text(dir / "log");
  const auto info = nets::onnx::read_graph_info_file(onnx);
  EXPECT_EQ(*info.find(nets::onnx::kKeyHead), "bins");
  ASSERT_EQ(alvinn("export --onnx " + alv + " -o " + onnx, dir / "log"), 0);
  EXPECT_NE(read_text(dir / "log").find("replaced the ONNX file"), std::string::npos);

  // Never over a model file (or any other kind), which stays as it was.
  const std::string before = read_text(alv);
  EXPECT_NE(alvinn("export --onnx " + alv + " -o " + alv, dir / "log"), 0);
  EXPECT_NE(read_text(dir / "log").find(alv), std::string::npos) << read_text(dir / "log");
  EXPECT_EQ(read_text(alv), before);
  // A missing or broken model file: one error naming it, nothing written.
  EXPECT_NE(alvinn("export --onnx " + (dir / "none.alv") + " -o " + (dir / "x.onnx"), dir / "log"),
            0);
  EXPECT_NE(read_text(dir / "log").find("none.alv"), std::string::npos) << read_text(dir / "log");
  EXPECT_FALSE(fs::exists(dir / "x.onnx"));
}

TEST(OnnxPolicyCommand, AnExportedMlpAndCnnDriveLikeTheirAlv) {
  TempDir dir;
  for (const auto& [arch, per_pixel] : {std::pair{"mlp", true}, std::pair{"cnn", false}}) {
    const std::string alv = save_test_model(dir, arch, per_pixel);
    const std::string onnx = dir / (std::string(arch) + ".onnx");
    ASSERT_EQ(alvinn("export --quiet --onnx " + alv + " -o " + onnx, dir / "log"), 0)
        << read_text(dir / "log");
    const std::string common = " --scenario oval --episodes 2 --workers 2 --length-m 250 --out ";
    const std::string a = dir / (std::string(arch) + "-alv"),
                      b = dir / (std::string(arch) + "-onnx");
    ASSERT_EQ(alvinn("drive --quiet --policy " + alv + common + a, dir / "a.log"), 0)
        << read_text(dir / "a.log");
    ASSERT_EQ(alvinn("drive --quiet --policy " + onnx + common + b, dir / "b.log"), 0)
        << read_text(dir / "b.log");
    const auto sa = stats_without_policy(a), sb = stats_without_policy(b);
    double worst = 0;
    expect_same_json(sa, sb, kSameDrivingRelTol, arch, &worst);
    std::printf(
        "[ measured ] %s: drive stats.json .alv vs .onnx, largest relative difference %.3g\n", arch,
        worst);
    // The untrained network steers by what it sees, wrongly: the same interventions both ways
    // are a real comparison, not two cars that never left the lane.
    EXPECT_GT(sa["aggregate"]["interventions"].get<int>(), 0) << arch;
  }
}

TEST(OnnxPolicyCommand, BenchScoresAnExportedModelLikeItsAlv) {
  TempDir dir;
  const std::string alv = save_test_model(dir, "cnn", false);
  const std::string onnx = dir / "cnn.onnx";
  ASSERT_EQ(alvinn("export --quiet --onnx " + alv + " -o " + onnx, dir / "log"), 0);
  const std::string bench = " bench --quiet --suite test-tiny --workers 2 --out ";
  ASSERT_EQ(alvinn(bench + (dir / "a.json") + " --policy " + alv, dir / "a.log"), 0)
      << read_text(dir / "a.log");
  ASSERT_EQ(alvinn(bench + (dir / "b.json") + " --policy " + onnx, dir / "b.log"), 0)
      << read_text(dir / "b.log");
  auto a = nlohmann::json::parse(read_text(dir / "a.json"));
  auto b = nlohmann::json::parse(read_text(dir / "b.json"));
  ASSERT_TRUE(a.contains("episodes")) << a.dump(2);
  double worst = 0;
  expect_same_json(a["episodes"], b["episodes"], kSameDrivingRelTol, "episodes", &worst);
  std::printf("[ measured ] bench results .alv vs .onnx, largest relative difference %.3g\n",
              worst);
}

TEST(OnnxPolicyCommand, AGraphThatBreaksTheContractStopsDriveAndBenchBeforeAnyEpisode) {
  TempDir dir;
  // A text file named .onnx, and an exported model of 2-channel frames, which no camera gives
  // and the contract does not allow.
  run_shell("echo 'not a graph' > " + (dir / "text.onnx"));
  nets::InputSpec in;
  in.channels = 2;
  nets::Model two = nets::make_model("in 2x30x32 | fc 30", nets::HeadKind::kBins, {}, in, 1, "t");
  nets::onnx::save_onnx(two, dir / "two.onnx");
  for (const auto& [file, problem] :
       {std::pair{dir / "text.onnx", std::string("not an ONNX file")},
        std::pair{dir / "two.onnx", std::string("the input 'frames' has shape [?, 2, 30, 32]")}}) {
    EXPECT_NE(alvinn("drive --quiet --policy " + file + " --out " + (dir / "run"), dir / "log"), 0);
    const std::string log = read_text(dir / "log");
    EXPECT_NE(log.find("alvinn: error: " + file + ": " + problem), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(dir / "run"));
    EXPECT_NE(
        alvinn("bench --quiet --suite test-tiny --policy " + file + " --out " + (dir / "r.json"),
               dir / "log"),
        0);
    EXPECT_NE(read_text(dir / "log").find(file + ": " + problem), std::string::npos)
        << read_text(dir / "log");
    EXPECT_FALSE(fs::exists(dir / "r.json"));
  }
}

}  // namespace
}  // namespace alvinn::tools
