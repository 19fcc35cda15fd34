// `alvinn dataset export` end to end with the built binary: a dataset recorded by `alvinn
// collect` (real SUMO, OSMesa) exported in the Minari layout and read back with h5py alone;
// bad sources and foreign output folders fail clearly and leave nothing behind.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/alvinn_binary.h"

namespace fs = std::filesystem;

namespace alvinn {
namespace {

const std::string kAlvinn = alvinn::testing::alvinn_binary();

using Result = testing::CommandResult;

Result alvinn(const std::string& args) { return testing::run_command("cd / && '" + kAlvinn + "' " + args); }

// tests/datasets/check_minari.py on an export and its sources: "OK\n" when they agree.
std::string run_check(const fs::path& out, const std::string& actions,
                      const std::vector<fs::path>& sources) {
  std::string cmd = "/usr/bin/python3 ";
  cmd.append(ALVINN_SOURCE_DIR).append("/tests/datasets/check_minari.py '");
  cmd.append(out.string()).append("' ").append(actions);
  for (const fs::path& s : sources) cmd.append(" '").append(s.string()).append("'");
  return testing::run_command(cmd).output;
}

class DatasetCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(ALVINN_BINARY_DIR) / "test-scratch" /
           ("dataset-cmd-" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "-" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // Two short expert episodes of the default scenario.
  fs::path collect() {
    const fs::path data = dir_ / "data";
    const Result r =
        alvinn("collect --episodes 2 --length-m 60 --traffic 5 --out '" + data.string() + "'");
    EXPECT_EQ(r.code, 0) << r.output;
    return data;
  }
  fs::path dir_;
};

TEST_F(DatasetCommand, ExportsACollectedDatasetThatH5pyReadsBack) {
  const fs::path data = collect(), out = dir_ / "minari";
  const Result r = alvinn("dataset export --format minari '" + data.string() + "' --out '" +
                          out.string() + "' --actions expert --id alvinn/oval-test-v0");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("2 episodes"), std::string::npos) << r.output;
  EXPECT_EQ(run_check(out, "expert", {data}), "OK\n");
  // Again without --force: refused, the export as it was; with --force: replaced.
  const Result again =
      alvinn("dataset export '" + data.string() + "' --out '" + out.string() + "'");
  EXPECT_NE(again.code, 0);
  EXPECT_NE(again.output.find("--force"), std::string::npos) << again.output;
  const Result forced =
      alvinn("dataset export '" + data.string() + "' --out '" + out.string() + "' --force");
  EXPECT_EQ(forced.code, 0) << forced.output;
  EXPECT_NE(forced.output.find("replaced"), std::string::npos) << forced.output;
  EXPECT_EQ(run_check(out, "driver", {data}), "OK\n");
}

TEST_F(DatasetCommand, ARunFolderExportsItsIterationsInOrder) {
  const fs::path data = collect(), run = dir_ / "run", out = dir_ / "minari";
  fs::create_directories(run);
  std::ofstream(run / "config.toml") << "# a DAgger run\n";
  for (const char* it : {"iter_00", "iter_01"}) {
    fs::create_directories(run / it);
    fs::copy(data, run / it / "data", fs::copy_options::recursive);
  }
  const Result r = alvinn("dataset export '" + run.string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("4 episodes"), std::string::npos) << r.output;
  EXPECT_EQ(run_check(out, "driver", {run / "iter_00" / "data", run / "iter_01" / "data"}), "OK\n");
  // An iteration's data alone is a dataset folder too; a run without iterations is an error.
  fs::remove_all(run / "iter_00");
  fs::remove_all(run / "iter_01");
  const Result empty =
      alvinn("dataset export '" + run.string() + "' --out '" + (dir_ / "x").string() + "'");
  EXPECT_NE(empty.code, 0);
  EXPECT_NE(empty.output.find("without iteration data"), std::string::npos) << empty.output;
}

TEST_F(DatasetCommand, BadSourcesNameTheFolderAndWriteNothing) {
  const fs::path out = dir_ / "minari";
  Result r =
      alvinn("dataset export '" + (dir_ / "nope").string() + "' --out '" + out.string() + "'");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("nope: no such folder"), std::string::npos) << r.output;
  fs::create_directories(dir_ / "plain");
  r = alvinn("dataset export '" + (dir_ / "plain").string() + "' --out '" + out.string() + "'");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("neither a dataset folder"), std::string::npos) << r.output;
  std::ofstream(dir_ / "plain" / "manifest.json") << "{ not json";
  r = alvinn("dataset export '" + (dir_ / "plain").string() + "' --out '" + out.string() + "'");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("manifest.json"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(DatasetCommand, AForeignOutputFolderIsRefusedAndKept) {
  const fs::path data = collect(), out = dir_ / "mine";
  fs::create_directories(out);
  std::ofstream(out / "notes.txt") << "keep me";
  const Result r =
      alvinn("dataset export '" + data.string() + "' --out '" + out.string() + "' --force");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find(out.string()), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out / "notes.txt"));
  EXPECT_FALSE(fs::exists(out / "data"));
}

}  // namespace
}  // namespace alvinn
