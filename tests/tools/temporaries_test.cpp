// One temporary naming and one clean-up for every writer of the program (common/text_file.h):
// each kind of output — model, episode (HDF5), manifest, video (MP4), PNG, PNG sequence,
// trajectories (CSV, FCD), results and leaderboard pages — is written as STEM.tmp-PID.EXT
// beside its target and renamed at the end, so that a writer killed at the last moment
// leaves exactly that temporary, which remove_stale_temporaries removes. A writer into a
// staged run folder (drive's, common/output_files.h) writes its temporary inside the staging
// folder OUT.tmp-PID[.EXT] (owned through OUT.tmp-PID[.EXT].lock), and it is the next run of
// the command that must remove what the killed one left. Each writer is stopped by the test
// hook just before its rename and killed there (real commands, real processes and signals).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/text_file.h"
#include "datasets/episode_file.h"
#include "tests/alvinn_binary.h"
#include "tests/datasets/test_util.h"

namespace {

namespace fs = std::filesystem;

// A writer: the command (run in `dir`), the target whose rename it is stopped before, and
// what it must have written before (a fixture command, "" for none).
struct Writer {
  const char* name;
  std::string setup;        // shell command run first in DIR
  std::string command;      // alvinn arguments, DIR for the folder
  std::string target;       // path below DIR of the file renamed last
  std::string staged = "";  // the run folder below DIR that is staged (target inside it)
};

using alvinn::testing::in_dir;

// The state and process group of process `pid` from /proc/PID/stat.
bool stat_of(pid_t pid, char& state, long& pgrp) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(in, line)) return false;
  const auto close = line.rfind(')');
  if (close == std::string::npos) return false;
  std::istringstream rest(line.substr(close + 2));
  long ppid = 0;
  rest >> state >> ppid >> pgrp;
  return true;
}

// The stopped process of process group `pgid`, or -1.
pid_t stopped_in_group(pid_t pgid) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string n = e.path().filename().string();
    if (n.find_first_not_of("0123456789") != std::string::npos) continue;
    char state = 0;
    long pgrp = 0;
    if (stat_of(std::stoi(n), state, pgrp) && pgrp == pgid && state == 'T') return std::stoi(n);
  }
  return -1;
}

// Every temporary (is_temporary_name) below `dir`, files and folders.
std::vector<fs::path> temporaries(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (alvinn::is_temporary_name(e.path().filename().string())) out.push_back(e.path());
  return out;
}

class EveryWriter : public ::testing::TestWithParam<Writer> {};

TEST_P(EveryWriter, LeavesOnlyItsNamedTemporaryWhenKilledBeforeTheRenameAndTheCleanUpRemovesIt) {
  const Writer& w = GetParam();
  char tmpl[] = "/tmp/alvinn-temporaries-XXXXXX";
  const fs::path dir = mkdtemp(tmpl);
  alvinn::datasets::write_episode_file(dir / "episode.h5",
                                       alvinn::datasets::testing::make_episode(12));
  if (!w.setup.empty()) {
    ASSERT_EQ(std::system(in_dir("cd DIR && (" + w.setup + ") > DIR/setup.log 2>&1", dir).c_str()),
              0)
        << alvinn::read_text_file(dir / "setup.log");
  }
  // A target already there (the manifest) must be untouched until the rename.
  std::error_code exists_error;
  const bool existed = fs::exists(dir / w.target, exists_error);
  const std::string before = existed ? alvinn::read_text_file(dir / w.target) : "";
  // A staged writer's file is written inside the staging folder, not at its final path.
  const std::string hook =
      w.staged.empty() ? "/" + w.target : "/" + fs::path(w.target).filename().string();
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    setenv("ALVINN_TEST_STOP_BEFORE_RENAME", hook.c_str(), 1);
    const std::string cmd = in_dir(
        "exec " + alvinn::testing::alvinn_binary() + " " + w.command + " > DIR/log 2>&1", dir);
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  setpgid(pid, pid);
  pid_t stopped = -1;
  int st = 0;
  for (int i = 0; i < 6000 && stopped < 0; ++i) {  // two minutes
    stopped = stopped_in_group(pid);
    if (stopped < 0 && waitpid(pid, &st, WNOHANG) == pid) break;
    if (stopped < 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const std::vector<fs::path> left = temporaries(dir);
  // The command (sh exec'd it, so it has the forked PID) names its staging folder.
  const fs::path staging =
      w.staged.empty() ? fs::path() : alvinn::testing::staging_folder(dir / w.staged, pid);
  const bool staging_was_there = !w.staged.empty() && fs::is_directory(staging);
  const bool staging_was_owned = !w.staged.empty() && fs::exists(staging.string() + ".lock");
  kill(-pid, SIGKILL);
  waitpid(pid, &st, 0);
  // The writer may be a worker, whose end its parent's does not wait for: until it is gone
  // (reaped by init), the clean-up below rightly keeps the temporaries of a live process.
  char state = 0;
  long pgrp = 0;
  for (int i = 0; i < 500 && stopped > 0 && stat_of(stopped, state, pgrp); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_GT(stopped, 0) << w.name << " never stopped before renaming " << w.target
                        << " (it wrote no temporary):\n"
                        << alvinn::read_text_file(dir / "log");
  if (!w.staged.empty()) {
    EXPECT_TRUE(staging_was_there) << w.name << ": no staging folder " << staging << " among "
                                   << ::testing::PrintToString(left);
    EXPECT_TRUE(staging_was_owned) << w.name << ": the staging folder had no lock file";
  }
  // Exactly one temporary for the file, named STEM.tmp-PID.EXT after the process that wrote it
  // (for a staged run, inside the staging folder named after the command's process).
  const fs::path target = dir / w.target;
  const std::string stem = target.stem().string(), ext = target.extension().string();
  const fs::path want = (w.staged.empty() ? target.parent_path() : staging) /
                        (stem + ".tmp-" + std::to_string(stopped) + ext);
  EXPECT_NE(std::find(left.begin(), left.end(), want), left.end())
      << w.name << ": no " << want << " among " << ::testing::PrintToString(left);
  if (existed) {
    EXPECT_EQ(alvinn::read_text_file(target), before) << w.name << ": replaced before its rename";
  } else {
    EXPECT_FALSE(fs::exists(target)) << w.name << ": the target exists before its rename";
  }
  if (w.staged.empty()) {
    // The one clean-up removes what the killed writer left.
    EXPECT_GE(alvinn::remove_stale_temporaries(dir, /*recursive=*/true), 1) << w.name;
  } else {
    // The command's own clean-up, in its next run, removes the killed run's staging folder.
    const std::string cmd =
        in_dir(alvinn::testing::alvinn_binary() + " " + w.command + " > DIR/rerun.log 2>&1", dir);
    EXPECT_EQ(std::system(cmd.c_str()), 0) << alvinn::read_text_file(dir / "rerun.log");
    EXPECT_TRUE(fs::exists(target)) << w.name << ": the rerun did not write " << target;
  }
  EXPECT_EQ(temporaries(dir), std::vector<fs::path>{}) << w.name;
  std::error_code ec;
  fs::remove_all(dir, ec);
}

const std::string kCollect =
    "collect --scenario oval --episodes 1 --length-m 30 --traffic 2 --out DIR/data";

INSTANTIATE_TEST_SUITE_P(
    Temporaries, EveryWriter,
    ::testing::Values(
        Writer{"model", "", "train --synthetic 300 --epochs 1 --out DIR/m.alv", "m.alv"},
        Writer{"episode file (HDF5)", "", kCollect, "data/episode_000000.h5"},
        Writer{"manifest (JSON)",
               "mkdir data && printf '{\"format\": \"alvinn-dataset\", "
               "\"format_version\": 1, \"episodes\": []}' > data/manifest.json",
               kCollect, "data/manifest.json"},
        Writer{"video (MP4)", "", "video DIR/episode.h5 -o DIR/v.mp4", "v.mp4"},
        Writer{"PNG sequence", "", "video DIR/episode.h5 --png-dir DIR/frames",
               "frames/frame_000000.png"},
        Writer{"contact sheet (PNG)", "", "video DIR/episode.h5 --contact-sheet DIR/sheet.png",
               "sheet.png"},
        Writer{"render (PNG)", "", "render --time 1 --out DIR/view", "view_ego.png"},
        Writer{"trajectory (CSV)", "", "drive --length-m 30 --quiet --out DIR/run",
               "run/episode_000.csv", "run"},
        Writer{"trajectory (FCD XML)", "", "drive --length-m 30 --quiet --out DIR/run",
               "run/episode_000.fcd.xml", "run"},
        Writer{"run stats (JSON)", "", "drive --length-m 30 --quiet --out DIR/run",
               "run/stats.json", "run"},
        // A dotted run folder: staged as run.tmp-PID.v2, the one naming rule.
        Writer{"run stats into a dotted folder (JSON)", "",
               "drive --length-m 30 --quiet --out DIR/run.v2", "run.v2/stats.json", "run.v2"},
        Writer{"results (JSON)", "", "bench --quiet --suite test-tiny --workers 1 --out DIR/r.json",
               "r.json"}),
    [](const ::testing::TestParamInfo<Writer>& info) {
      std::string n;
      for (char c : std::string(info.param.name))
        n += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      return n;
    });

}  // namespace
