// Staged run folders (common/output_files.h): a run goes in place whole, and whatever the user
// put at the target while it ran is never replaced.
#include "common/output_files.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <string>
#include <string_view>

#include "common/error.h"
#include "common/text_file.h"

namespace fs = std::filesystem;

namespace alvinn {
namespace {

// A run kind of the tests: its marker is run.txt holding "a test run".
const FolderKind kTestRun = {
    "a test run", "run.txt", [](const fs::path& p) { return file_head(p, 10) == "a test run"; },
    [](std::string_view n) { return n == "run.txt" || n.starts_with("episode_"); }};

class Staged : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(ALVINN_BINARY_DIR) / "test-scratch" / ("staged-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  static void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
  static std::string read(const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  fs::path dir_;
};

TEST_F(Staged, ARunGoesInPlaceWholeAndReplacesAnOldOneOnlyWhenAllowed) {
  const fs::path target = dir_ / "out";
  {
    StagedFolder s(target, kTestRun, false, "--force");
    write(s.path() / "run.txt", "a test run 1");
    EXPECT_FALSE(fs::exists(target));
    s.commit();
  }
  EXPECT_EQ(read(target / "run.txt"), "a test run 1");
  EXPECT_THROW(StagedFolder(target, kTestRun, false, "--force"), Error);
  {
    StagedFolder s(target, kTestRun, true, "--force");
    EXPECT_TRUE(s.replaces());
    write(s.path() / "run.txt", "a test run 2");
    s.commit();
  }
  EXPECT_EQ(read(target / "run.txt"), "a test run 2");
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().filename(), "out");
}

// The target was absent when the run began; the user saved a file there meanwhile. It stays,
// and so does the new run (the error says where).
TEST_F(Staged, WhatAppearsAtTheTargetDuringTheRunIsNeverReplaced) {
  const fs::path target = dir_ / "out";
  StagedFolder s(target, kTestRun, true, "--force");
  write(s.path() / "run.txt", "a test run");
  fs::create_directories(target);
  write(target / "notes.txt", "mine");
  try {
    s.commit();
    FAIL() << "commit replaced a folder of other files";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("changed during the run"), std::string::npos) << m;
    EXPECT_NE(m.find(s.path().string()), std::string::npos) << m;
  }
  EXPECT_EQ(read(target / "notes.txt"), "mine");
  EXPECT_EQ(read(s.path() / "run.txt"), "a test run");
}

// `out/` (what tab completion gives) names the folder out: staged beside it, not inside.
TEST_F(Staged, ATrailingSeparatorNamesTheFolderItself) {
  fs::create_directories(dir_ / "out");
  {
    StagedFolder s(dir_.string() + "/out/", kTestRun, false, "--force");
    EXPECT_EQ(s.path().parent_path(), dir_);
    write(s.path() / "run.txt", "a test run");
    s.commit();
  }
  EXPECT_EQ(read(dir_ / "out" / "run.txt"), "a test run");
}

// Starts a run into `target` in a child process and kills it (kill -9) while it runs: what a
// crash leaves. Returns the staging folder it left.
fs::path staging_of_a_killed_run(const fs::path& target) {
  int ready[2];
  EXPECT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(ready[0]);
    StagedFolder s(target, kTestRun, false, "--force");
    std::ofstream(s.path() / "episode_000.csv") << "half";
    const std::string where = s.path().string();
    (void)!::write(ready[1], where.data(), where.size());
    ::close(ready[1]);
    ::pause();
    ::_exit(0);
  }
  ::close(ready[1]);
  std::string where;
  char buf[512];
  for (ssize_t n; (n = ::read(ready[0], buf, sizeof buf)) > 0;)
    where.append(buf, static_cast<std::size_t>(n));
  ::close(ready[0]);
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  return where;
}

// Review of issue 19: for --out out.v2 the staging folder is out.tmp-PID.v2 (the one naming
// rule keeps the extension last) but the clean-up looked for out.v2.tmp-*, so a killed run's
// staging folder stayed forever. And a folder merely named like a staging folder (no lock
// file saying so) is the user's, never deleted.
TEST_F(Staged, ADottedTargetsStagingFolderLeftByAKilledRunIsRemovedByTheNextRun) {
  const fs::path target = dir_ / "out.v2";
  const fs::path left = staging_of_a_killed_run(target);
  EXPECT_EQ(left.filename().string().rfind("out.tmp-", 0), 0u) << left;
  ASSERT_TRUE(fs::exists(left / "episode_000.csv")) << left;
  EXPECT_TRUE(is_temporary_of(target, left.filename().string()));
  EXPECT_FALSE(is_temporary_of(target, "out.tmp-12"));
  EXPECT_FALSE(is_temporary_of(target, "out.v2.tmp-12"));
  const fs::path users = dir_ / "out.tmp-4242.v2";  // the user's own, no lock file beside it
  fs::create_directories(users);
  write(users / "photo.jpg", "mine");
  {
    StagedFolder s(target, kTestRun, false, "--force");
    EXPECT_FALSE(fs::exists(left)) << "the killed run's staging folder was not removed";
    EXPECT_FALSE(fs::exists(left.string() + ".lock"));
    write(s.path() / "run.txt", "a test run");
    s.commit();
  }
  EXPECT_EQ(read(users / "photo.jpg"), "mine");
  EXPECT_EQ(read(target / "run.txt"), "a test run");
}

}  // namespace
}  // namespace alvinn
