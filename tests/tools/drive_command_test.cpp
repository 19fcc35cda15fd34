// `alvinn drive` / `alvinn scenarios` end to end: the real binary, real SUMO, networks made
// by netgenerate in the test.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <vector>

#include "drive/world/subprocess.h"
#include "tests/alvinn_binary.h"
#include "tests/drive/test_util.h"

namespace alvinn::drive {
namespace {

using testing::ScratchDir;
namespace fs = std::filesystem;

const std::string kAlvinn = alvinn::testing::alvinn_binary();

struct CmdResult {
  int status;
  std::string output;
};

// Runs `alvinn ARGS` from / with `env` ("VAR=value ...", may be empty) set for it.
CmdResult alvinn_in(const std::string& env, const std::string& args, const ScratchDir& dir) {
  const std::string log = dir.file("log.txt");
  fs::remove(log);
  const std::string cmd = "cd / && " + env + " " + kAlvinn + " " + args + " > " + log + " 2>&1";
  const int st = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, ss.str()};
}

CmdResult alvinn(const std::string& args, const ScratchDir& dir) {
  return alvinn_in("", args, dir);
}

nlohmann::json stats(const std::string& dir) {
  std::ifstream in(dir + "/stats.json");
  return nlohmann::json::parse(in);
}

TEST(DriveCommand, ScenariosListsTheBuiltins) {
  ScratchDir dir("cmd-scenarios");
  const CmdResult r = alvinn("scenarios", dir);
  EXPECT_EQ(r.status, 0);
  for (const char* n : {"oval", "country", "boulevard", "[default]"}) {
    EXPECT_NE(r.output.find(n), std::string::npos) << r.output;
  }
}

TEST(DriveCommand, WritesStatsTrajectoriesAndTheNetworkFromAnyFolder) {
  ScratchDir dir("cmd-basic");
  const std::string out = dir.file("out");
  const CmdResult r = alvinn("drive --scenario oval --episodes 1 --length-m 300 --out " + out, dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("all"), std::string::npos);  // the summary table
  const auto j = stats(out);
  EXPECT_EQ(j["episodes"].size(), 1u);
  EXPECT_GE(j["aggregate"]["km"].get<double>(), 0.3);
  EXPECT_EQ(j["aggregate"]["interventions"].get<int>(), 0);
  EXPECT_TRUE(fs::is_regular_file(out + "/episode_000.csv"));
  EXPECT_TRUE(fs::is_regular_file(out + "/network.net.xml"));
  std::ifstream fcd(out + "/episode_000.fcd.xml");
  std::string first, second;
  std::getline(fcd, first);
  std::getline(fcd, second);
  EXPECT_EQ(second, "<fcd-export>");
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  }
}

TEST(DriveCommand, TwoWorkersGiveTheSameStatsAsOne) {
  ScratchDir dir("cmd-workers");
  const std::string args =
      "drive --scenario boulevard --episodes 3 --length-m 250 --seed 4 --quiet";
  ASSERT_EQ(alvinn(args + " --workers 1 --out " + dir.file("w1"), dir).status, 0);
  ASSERT_EQ(alvinn(args + " --workers 2 --out " + dir.file("w2"), dir).status, 0);
  auto a = stats(dir.file("w1")), b = stats(dir.file("w2"));
  EXPECT_EQ(a["episodes"], b["episodes"]);
  EXPECT_EQ(a["aggregate"], b["aggregate"]);
  std::ifstream t1(dir.file("w1") + "/episode_002.csv"), t2(dir.file("w2") + "/episode_002.csv");
  std::stringstream s1, s2;
  s1 << t1.rdbuf();
  s2 << t2.rdbuf();
  EXPECT_EQ(s1.str(), s2.str());
}

TEST(DriveCommand, AKilledWorkerIsRecordedAndTheRunCompletes) {
  ScratchDir dir("cmd-kill");
  const CmdResult r = alvinn(
      "drive --episodes 2 --length-m 200 --debug-kill-episode 1 --out " + dir.file("o"), dir);
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = stats(dir.file("o"));
  EXPECT_EQ(j["episodes"][1]["attempts"].get<int>(), 2);
  EXPECT_TRUE(j["episodes"][1]["ok"].get<bool>());
  EXPECT_NE(j["episodes"][1]["failures"][0].get<std::string>().find("killed by signal 9"),
            std::string::npos);
  EXPECT_EQ(j["episodes"][0]["attempts"].get<int>(), 1);
}

TEST(DriveCommand, BadScenarioFailsNamingTheFileAndWritesNothing) {
  ScratchDir dir("cmd-bad");
  testing::write_text(dir.file("bad.toml"), "name = 3\n[network\n");
  const CmdResult r =
      alvinn("drive --scenario " + dir.file("bad.toml") + " --out " + dir.file("o"), dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("bad.toml"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.file("o")));
}

TEST(DriveCommand, NonexistentRouteEdgeFailsNamingTheScenario) {
  ScratchDir dir("cmd-route");
  const std::string toml = testing::write_straight_scenario(dir);
  std::string text;
  {
    std::ifstream in(toml);
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  text.replace(text.find("[\"fwd\"]"), 7, "[\"fwd\", \"ghost\"]");
  testing::write_text(toml, text);
  const CmdResult r = alvinn("drive --scenario " + toml + " --out " + dir.file("o"), dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("straight.toml"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ghost"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.file("o")));
}

// Issue 19, item 1: a scenario's name became WORK/NAME.net.xml, so an absolute name wrote
// (and, when netconvert refused the network, deleted) a file anywhere, and "../.." climbed out
// of the scratch folder. A name from a file stays a name: such scenarios are refused, naming
// the file, and nothing outside the run's own folders is touched.
TEST(DriveCommand, AScenarioNameThatIsAPathIsRefusedAndTouchesNothing) {
  ScratchDir dir("cmd-name");
  const std::string victim = dir.file("victim.net.xml");
  testing::write_text(victim, "precious\n");
  testing::write_text(dir.file("bad.nod.xml"), "this is not XML\n");
  testing::write_text(dir.file("bad.edg.xml"), "neither is this\n");
  testing::write_text(dir.file("abs.toml"), "name = \"" + dir.file("victim") +
                                                "\"\n[network]\nnodes = \"bad.nod.xml\"\n"
                                                "edges = \"bad.edg.xml\"\n");
  const std::string tmp = dir.file("tmp");
  fs::create_directories(tmp);
  CmdResult r =
      alvinn_in("TMPDIR=" + tmp,
                "drive --scenario " + dir.file("abs.toml") + " --out " + dir.file("o1"), dir);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("abs.toml"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not a plain name"), std::string::npos) << r.output;
  EXPECT_EQ(testing::read_text(victim), "precious\n");

  // A relative climb, on a network that builds: nothing lands beside the scratch folders.
  const std::string toml = testing::write_straight_scenario(dir);
  std::string text = testing::read_text(toml);
  text.replace(text.find("name = \"straight\""), 17, "name = \"../../escaped\"");
  testing::write_text(toml, text);
  r = alvinn_in("TMPDIR=" + tmp, "drive --scenario " + toml + " --out " + dir.file("o2"), dir);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("not a plain name"), std::string::npos) << r.output;
  for (const auto& e : fs::recursive_directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().string().find("escaped"), std::string::npos) << e.path();
  }
}

// Issue 19, item 7: values were not checked — --traffic 1000000000 never finished,
// --traffic -3 and --length-m -5 or nan were silently replaced by the scenario's own,
// --episodes 2000000000 ended in "unexpected error: std::bad_alloc", and a lane the road
// does not have was clamped to one it has. Each is an error now, with the range said.
TEST(DriveCommand, ValuesOutsideTheirRangeAreErrorsThatSayTheRange) {
  ScratchDir dir("cmd-ranges");
  struct Case {
    std::string args, says;
  };
  for (const Case& c : std::vector<Case>{{"--traffic 1000000000", "0..2000"},
                                         {"--traffic -3", "0..2000"},
                                         {"--length-m -5", "[0, 1000000]"},
                                         {"--length-m nan", "[0, 1000000]"},
                                         {"--episodes 2000000000", "1..100000"},
                                         {"--workers 0", "1..64"}}) {
    // Killed after a minute: the unchecked --traffic never finished.
    const CmdResult r =
        alvinn_in("timeout -s KILL 60",
                  "drive --length-m 50 " + c.args + " --quiet --out " + dir.file("o"), dir);
    EXPECT_NE(r.status, 0) << c.args;
    EXPECT_NE(r.status, 137) << c.args << ": did not finish";
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << ": " << r.output;
    EXPECT_EQ(r.output.find("unexpected error"), std::string::npos) << c.args << ": " << r.output;
    EXPECT_FALSE(fs::exists(dir.file("o"))) << c.args;
  }
  // The oval has two lanes; the straight road one.
  CmdResult r = alvinn("drive --scenario oval:lane=7 --length-m 50 --out " + dir.file("o"), dir);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("lane 7"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("2 lanes"), std::string::npos) << r.output;
  const std::string toml = testing::write_straight_scenario(dir);
  std::string text = testing::read_text(toml);
  text.replace(text.find("[ego]\n"), 6, "[ego]\nlane = 1\n");
  testing::write_text(toml, text);
  r = alvinn("drive --scenario " + toml + " --length-m 50 --out " + dir.file("o"), dir);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("straight.toml"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("lane 1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 lane"), std::string::npos) << r.output;
}

// Issue 19, item 11: a network whose lanes allow only other vehicle classes failed with
// SUMO's "Invalid departlane definition", naming the scratch copy of the network (deleted
// by then). The error names the user's file and says the problem in the user's terms.
TEST(DriveCommand, ANetworkOnlyForOtherVehicleClassesIsSaidSoNamingTheUsersFile) {
  ScratchDir dir("cmd-vclass");
  const std::string toml = testing::write_straight_scenario(dir);
  std::string edges = testing::read_text(dir.file("straight.edg.xml"));
  for (std::size_t at = edges.find("speed="); at != std::string::npos;
       at = edges.find("speed=", at + 20))
    edges.insert(at, "allow=\"bus coach\" ");  // two classes: one would be the ego's
  testing::write_text(dir.file("straight.edg.xml"), edges);
  const std::string tmp = dir.file("tmp");
  fs::create_directories(tmp);
  const CmdResult r =
      alvinn_in("TMPDIR=" + tmp, "drive --scenario " + toml + " --out " + dir.file("o"), dir);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("straight.toml"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bus"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("departlane"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find(tmp), std::string::npos) << "names a scratch file: " << r.output;
}

// Issue 19, items 4 and 11: an output folder that cannot be written was found out only after
// every episode had run, as "unexpected error" (exit 2). It is checked before any work now.
TEST(DriveCommand, AnUnwritableOutputFailsBeforeAnyEpisodeNamingTheFolder) {
  ScratchDir dir("cmd-unwritable");
  testing::write_text(dir.file("file"), "a file, not a folder\n");
  for (const std::string& out : {std::string("/proc/alvinn-test/o"), dir.file("file") + "/o"}) {
    const CmdResult r = alvinn("drive --episodes 2 --length-m 100 --out " + out, dir);
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find(fs::path(out).parent_path().string()), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("unexpected"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("episode 0"), std::string::npos) << "drove first: " << r.output;
  }
}

// Issue 19, item 4: `drive` into the folder of an earlier run left that run's episode files
// beside the new stats.json, which did not list them; and a run that failed writing (a full
// disk) left its partial files beside the older stats.json. An earlier run is replaced
// whole, and only when asked (--force); a failed run leaves the folder as it was.
TEST(DriveCommand, AnEarlierRunIsReplacedWholeOnlyWithForceAndAFailedRunLeavesItAsItWas) {
  ScratchDir dir("cmd-rerun");
  const std::string out = dir.file("o");
  ASSERT_EQ(alvinn("drive --episodes 2 --length-m 60 --quiet --out " + out, dir).status, 0);
  const std::string first = testing::read_text(out + "/stats.json");
  const std::string first_csv = testing::read_text(out + "/episode_000.csv");
  CmdResult r = alvinn("drive --episodes 1 --length-m 60 --quiet --out " + out, dir);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;
  EXPECT_EQ(testing::read_text(out + "/stats.json"), first);
  // A run that cannot write its files (every file limited to 128 KiB, as a full disk would
  // stop it: the network SUMO builds fits, the long episode's trajectory does not) fails
  // and leaves the earlier run whole.
  r = alvinn_in("trap '' XFSZ; ulimit -f 128;",
                "drive --episodes 1 --length-m 2500 --quiet --force --out " + out, dir);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("episode_000"), std::string::npos) << r.output;
  EXPECT_EQ(testing::read_text(out + "/stats.json"), first);
  EXPECT_EQ(testing::read_text(out + "/episode_000.csv"), first_csv);
  EXPECT_TRUE(fs::exists(out + "/episode_001.csv"));
  // With --force the new run replaces the old one whole: nothing of the earlier run stays.
  r = alvinn("drive --episodes 1 --length-m 60 --quiet --force --out " + out, dir);
  ASSERT_EQ(r.status, 0) << r.output;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(out)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"episode_000.csv", "episode_000.fcd.xml",
                                             "network.net.xml", "stats.json"}));
  EXPECT_EQ(stats(out)["episodes"].size(), 1u);
  // A folder of other files is refused, --force or not.
  fs::create_directories(dir.file("mine"));
  testing::write_text(dir.file("mine") + "/notes.txt", "mine\n");
  r = alvinn("drive --length-m 60 --force --out " + dir.file("mine"), dir);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("notes.txt"), std::string::npos) << r.output;
  EXPECT_EQ(testing::read_text(dir.file("mine") + "/notes.txt"), "mine\n");
}

TEST(DriveCommand, MissingNetworkFileFails) {
  ScratchDir dir("cmd-nonet");
  const CmdResult r =
      alvinn("drive --net " + dir.file("none.net.xml") + " --out " + dir.file("o"), dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("none.net.xml"), std::string::npos) << r.output;
}

// The children of process `pid` (/proc/PID/task/*/children).
std::vector<pid_t> children_of(pid_t pid) {
  std::vector<pid_t> out;
  std::error_code ec;
  for (const auto& t : fs::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec)) {
    std::ifstream in(t.path() / "children");
    for (pid_t c; in >> c;) out.push_back(c);
  }
  return out;
}

// True while `pid` runs (a zombie waiting for its reaper does not).
bool running(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(in, line)) return false;
  const auto close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] != 'Z';
}

// The alvinn-* scratch folders in `tmp`.
std::vector<std::string> scratch_folders(const std::string& tmp) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(tmp))
    if (e.path().filename().string().rfind("alvinn-", 0) == 0) out.push_back(e.path().string());
  return out;
}

class KilledParent : public ::testing::TestWithParam<int> {};

// Issue 19, item 6: after kill -9, SIGTERM or SIGINT of `alvinn drive` its workers went on
// running (and writing), and its scratch folder stayed in the temporary directory. Workers
// die with their parent now, and the scratch folder goes with them.
TEST_P(KilledParent, ItsWorkersAndItsScratchFolderGoWithIt) {
  const int sig = GetParam();
  ScratchDir dir("cmd-killed-" + std::to_string(sig));
  const std::string tmp = dir.file("tmp");
  fs::create_directories(tmp);
  const pid_t pid = fork();
  if (pid == 0) {
    setenv("TMPDIR", tmp.c_str(), 1);
    if (!freopen(dir.file("log.txt").c_str(), "w", stdout) ||
        !freopen(dir.file("log.txt").c_str(), "a", stderr))
      _exit(126);
    execl(kAlvinn.c_str(), kAlvinn.c_str(), "drive", "--episodes", "4", "--workers", "2",
          "--length-m", "1000000", "--traffic", "20", "--quiet", "--out", dir.file("o").c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  ASSERT_GT(pid, 0);
  // Running once two workers (forks of alvinn itself, not netconvert) have started.
  std::vector<pid_t> forks;
  for (int i = 0; i < 3000 && forks.size() < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    forks.clear();
    for (pid_t c : children_of(pid)) {
      std::error_code ec;
      if (fs::read_symlink("/proc/" + std::to_string(c) + "/exe", ec) == fs::path(kAlvinn))
        forks.push_back(c);
    }
  }
  ASSERT_GE(forks.size(), 2u) << testing::read_text(dir.file("log.txt"));
  ASSERT_FALSE(scratch_folders(tmp).empty());
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the workers are driving
  kill(pid, sig);
  int st = 0;
  ASSERT_EQ(waitpid(pid, &st, 0), pid);
  bool gone = false;
  for (int i = 0; i < 500 && !gone; ++i) {  // 10 s
    gone = scratch_folders(tmp).empty();
    for (pid_t c : forks) gone = gone && !running(c);
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (pid_t c : forks) {
    EXPECT_FALSE(running(c)) << "process " << c << " outlived its parent";
    if (running(c)) kill(c, SIGKILL);
  }
  EXPECT_EQ(scratch_folders(tmp), std::vector<std::string>{});
}

INSTANTIATE_TEST_SUITE_P(Drive, KilledParent, ::testing::Values(SIGKILL, SIGTERM, SIGINT));

// What a command killed with its whole process group (or by a machine going down) leaves,
// the next command that makes a scratch folder removes.
TEST(DriveCommand, TheNextRunRemovesScratchFoldersOfProcessesThatAreGone) {
  ScratchDir dir("cmd-stale-scratch");
  const std::string tmp = dir.file("tmp");
  fs::create_directories(tmp + "/alvinn-drive-999999999-AbCdEf/net_oval");
  testing::write_text(tmp + "/alvinn-drive-999999999-AbCdEf/net_oval/oval.net.xml", "x");
  fs::create_directories(tmp + "/alvinn-drive-" + std::to_string(getpid()) + "-AbCdEf");
  const CmdResult r =
      alvinn_in("TMPDIR=" + tmp, "drive --length-m 50 --quiet --out " + dir.file("o"), dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(tmp + "/alvinn-drive-999999999-AbCdEf"));
  EXPECT_TRUE(fs::exists(tmp + "/alvinn-drive-" + std::to_string(getpid()) + "-AbCdEf"))
      << "the folder of a running process was removed";
}

class NetgenerateNetwork : public ::testing::TestWithParam<std::string> {};

// Acceptance: `alvinn drive --net` on networks netgenerate makes here (with its default
// junction-internal lanes, which drive rebuilds away).
TEST_P(NetgenerateNetwork, DrivesAnAutomaticRouteWithTraffic) {
  ScratchDir dir("cmd-net-" + GetParam());
  const std::string net = dir.file("gen.net.xml");
  std::vector<std::string> argv = {"netgenerate", "--seed", "5", "-o", net};
  if (GetParam() == "grid") {
    argv.insert(argv.end(), {"--grid", "--grid.number", "4", "--grid.length", "200"});
  } else {
    argv.insert(argv.end(), {"--rand", "--rand.iterations", "60", "--rand.min-distance", "120"});
  }
  ASSERT_EQ(run_command(argv, dir.file("netgenerate.log")), 0)
      << tail_of_file(dir.file("netgenerate.log"), 5);
  const CmdResult r = alvinn(
      "drive --net " + net + " --episodes 1 --length-m 400 --traffic 15 --out " + dir.file("o"),
      dir);
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = stats(dir.file("o"));
  const auto& e = j["episodes"][0];
  ASSERT_TRUE(e["ok"].get<bool>());
  EXPECT_GT(e["route_length_m"].get<double>(), 300.0);
  EXPECT_GT(e["metrics"]["distance_m"].get<double>(), 250.0);
  EXPECT_GT(e["metrics"]["mean_traffic_vehicles"].get<double>(), 5.0);
  EXPECT_EQ(e["metrics"]["collisions"].get<int>(), 0);
}

INSTANTIATE_TEST_SUITE_P(Drive, NetgenerateNetwork, ::testing::Values("grid", "random"));

}  // namespace
}  // namespace alvinn::drive
