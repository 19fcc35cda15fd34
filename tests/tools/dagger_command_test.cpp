// `alvinn dagger`, `alvinn collect` and `alvinn train --data` end to end with the built
// binary (real SUMO, OSMesa, HDF5): a tiny DAgger run, killed with SIGKILL at several
// moments and resumed, ends with the same dataset as an uninterrupted run; finished runs are
// not overwritten; bad configs and corrupt or foreign episode files are rejected clearly.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "common/hash.h"
#include "common/text_file.h"
#include "datasets/episode_file.h"
#include "datasets/manifest.h"
#include "tests/alvinn_binary.h"
#include "tests/tools/tiny_dagger_config.h"

namespace fs = std::filesystem;

namespace {

const std::string kAlvinn = alvinn::testing::alvinn_binary();

const char* const kTinyConfig = alvinn::testing::kTinyDaggerConfig;

using Result = alvinn::testing::CommandResult;

// Runs `alvinn ARGS` through the shell, capturing stdout and stderr.
Result run(const std::string& args, const fs::path& log) {
  const std::string cmd = "'" + kAlvinn + "' " + args + " > '" + log.string() + "' 2>&1";
  const int st = std::system(cmd.c_str());
  Result r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream in(log);
  r.output.assign(std::istreambuf_iterator<char>(in), {});
  return r;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// The bytes of a vector, added to h.
template <typename T>
void hash_into(alvinn::Fnv1a64& h, const std::vector<T>& v) {
  h.update(v.data(), v.size() * sizeof(T));
}

// Hash of an episode's recorded content. The manifest's file hashes cannot be compared
// across runs: HDF5 stores object modification times in the file (track_times), so two
// identical recordings differ in a few header bytes.
std::string content_hash(const fs::path& file) {
  const auto e = alvinn::datasets::read_episode_file(file);
  alvinn::Fnv1a64 h;
  hash_into(h, e.frames);
  hash_into(h, e.time_s);
  hash_into(h, e.expert_curvature_per_m);
  hash_into(h, e.expert_bin);
  hash_into(h, e.driver_curvature_per_m);
  hash_into(h, e.driver_is_expert);
  hash_into(h, e.x_m);
  hash_into(h, e.y_m);
  hash_into(h, e.heading_rad);
  hash_into(h, e.lateral_offset_m);
  hash_into(h, e.intervention);
  hash_into(h, e.recovery.frames);
  const std::vector<std::uint64_t> attrs = {e.seed, static_cast<std::uint64_t>(e.dagger_iteration)};
  hash_into(h, attrs);
  return std::to_string(h.value());
}

// "iter_NN/file" -> steps and content hash of every episode counted in the run's
// iteration datasets, in manifest order.
std::vector<std::pair<std::string, std::string>> dataset_hashes(const fs::path& run_dir) {
  std::vector<std::pair<std::string, std::string>> h;
  for (int i = 0; fs::exists(run_dir / ("iter_0" + std::to_string(i))); ++i) {
    const std::string it = "iter_0" + std::to_string(i);
    const fs::path dir = run_dir / it / "data";
    if (!fs::exists(dir / "manifest.json")) continue;
    for (const auto& e : alvinn::datasets::read_manifest(dir).episodes) {
      h.emplace_back(it + "/" + e.file, std::to_string(e.steps) + ":" + content_hash(dir / e.file));
    }
  }
  return h;
}

Result run_resume(const fs::path& run_dir) {
  return run("dagger --resume '" + run_dir.string() + "'", run_dir.string() + ".resume.log");
}

class DaggerCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    char tmpl[] = "/tmp/alvinn-dagger-test-XXXXXX";
    root_ = mkdtemp(tmpl);
    write(root_ / "tiny.toml", kTinyConfig);
    const Result r = run("dagger --config '" + (root_ / "tiny.toml").string() + "' --out '" +
                             (root_ / "full").string() + "'",
                         root_ / "full.log");
    full_code_ = r.code;
    full_output_ = r.output;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  void SetUp() override { ASSERT_EQ(full_code_, 0) << full_output_; }

  static fs::path root_;
  static int full_code_;
  static std::string full_output_;
};
fs::path DaggerCommand::root_;
int DaggerCommand::full_code_ = -1;
std::string DaggerCommand::full_output_;

TEST_F(DaggerCommand, TinyRunWritesEveryStepAndAReport) {
  const fs::path run = root_ / "full";
  for (const char* f :
       {"config.toml", "iter_00/model.alv", "iter_00/metrics.json", "iter_01/model.alv",
        "iter_01/validation.json", "iter_01/heldout.json", "best.alv", "summary.json", "report.md",
        "report.html", "dagger_iterations.png", "dagger_iterations.svg", "dagger_lateral_offset.png",
        "dagger_lateral_offset.svg"}) {
    EXPECT_TRUE(fs::exists(run / f)) << f;
  }
  const auto h = dataset_hashes(run);
  EXPECT_EQ(h.size(), 4u);  // 2 iterations x 2 episodes
  EXPECT_NE(full_output_.find("iteration 1"), std::string::npos);
  EXPECT_NE(full_output_.find("DAgger cnn"), std::string::npos) << full_output_;
  // The iteration-1 episodes were driven by the learner (beta = 0) and labelled by the expert.
  const auto m = alvinn::datasets::read_manifest(run / "iter_01" / "data");
  ASSERT_FALSE(m.episodes.empty());
  const auto e = alvinn::datasets::read_episode_file(run / "iter_01" / "data" / m.episodes[0].file);
  EXPECT_EQ(e.dagger_iteration, 1);
  EXPECT_EQ(e.beta, 0.0);
  for (std::size_t i = 0; i < e.steps(); ++i) EXPECT_EQ(e.driver_is_expert[i], 0);
}

// Starts `alvinn ARGS` in its own process group (so that a kill takes its workers too, as
// a machine crash would), output appended to `log`; `stop_before_rename` sets the writers'
// test hook (common/text_file.h) for targets ending in it.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log,
            const std::string& stop_before_rename = "") {
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    if (!stop_before_rename.empty())
      setenv("ALVINN_TEST_STOP_BEFORE_RENAME", stop_before_rename.c_str(), 1);
    if (!freopen(log.c_str(), "a", stdout) || !freopen(log.c_str(), "a", stderr)) _exit(126);
    std::vector<char*> argv = {const_cast<char*>(kAlvinn.c_str())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(kAlvinn.c_str(), argv.data());
    _exit(127);
  }
  setpgid(pid, pid);
  return pid;
}

// Waits until `file` exists (or the process ends); true when it appeared while running.
bool wait_for(const fs::path& file, pid_t pid) {
  for (int i = 0; i < 6000; ++i) {  // at most 2 minutes
    if (fs::exists(file)) return true;
    int st = 0;
    if (waitpid(pid, &st, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

TEST_F(DaggerCommand, KilledAtAnyMomentAndResumedGivesTheSameDataset) {
  const auto want = dataset_hashes(root_ / "full");
  ASSERT_EQ(want.size(), 4u);
  const fs::path run = root_ / "killed";
  const fs::path log = root_ / "killed.log";
  // Moments: mid-collection (one episode counted), right after a model file landed (its
  // train.json not yet or just written, evaluation starting), mid-collection of iteration 1,
  // and during the last evaluations. Each time the whole process group dies by SIGKILL,
  // then the run is resumed.
  const std::vector<fs::path> moments = {
      run / "iter_00" / "data" / "manifest.json", run / "iter_00" / "model.alv",
      run / "iter_01" / "data" / "manifest.json", run / "iter_01" / "train.json"};
  std::vector<std::string> args = {"dagger", "--config", (root_ / "tiny.toml").string(), "--out",
                                   run.string()};
  int killed = 0;
  for (const auto& m : moments) {
    const pid_t pid = spawn(args, log);
    ASSERT_GT(pid, 0);
    if (wait_for(m, pid)) {
      kill(-pid, SIGKILL);
      ++killed;
    }
    int st = 0;
    waitpid(pid, &st, 0);
    kill(-pid, SIGKILL);  // workers still running after their parent ended
    args = {"dagger", "--resume", run.string()};
    if (!fs::exists(run / "config.toml"))
      args = {"dagger", "--config", (root_ / "tiny.toml").string(), "--out", run.string()};
  }
  EXPECT_GE(killed, 3) << "the run finished before most kill moments";
  const Result r = run_resume(run);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(dataset_hashes(run), want);
  // Leftovers of killed writers in the dataset folders were cleaned up.
  for (const char* it : {"iter_00", "iter_01"}) {
    for (const auto& e : fs::directory_iterator(run / it / "data")) {
      EXPECT_FALSE(alvinn::is_temporary_name(e.path().filename().string())) << e.path();
    }
  }
  // The resumed run's final model equals the uninterrupted one's (deterministic training).
  const std::string model = alvinn::read_text_file(run / "iter_01" / "model.alv");
  EXPECT_FALSE(model.empty());
  EXPECT_TRUE(model == alvinn::read_text_file(root_ / "full" / "iter_01" / "model.alv"))
      << "the final model differs after resuming";
}

// Every file below `dir` that is a writer's temporary (common/text_file.h).
std::vector<fs::path> temporaries_below(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (alvinn::is_temporary_name(e.path().filename().string())) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST_F(DaggerCommand, ModelSaveKilledMidWriteIsCleanedUpByTheResumedRun) {
  const fs::path run = root_ / "killed-save";
  const fs::path log = root_ / "killed-save.log";
  // The run stops itself once iteration 0's model is complete in its temporary, before the
  // rename; it is killed right there, with the whole process group.
  const pid_t pid =
      spawn({"dagger", "--config", (root_ / "tiny.toml").string(), "--out", run.string()}, log,
            "/iter_00/model.alv");
  ASSERT_GT(pid, 0);
  int st = 0;
  ASSERT_EQ(waitpid(pid, &st, WUNTRACED), pid);
  ASSERT_TRUE(WIFSTOPPED(st)) << "the run ended before saving a model";
  const fs::path tmp = run / "iter_00" / ("model.tmp-" + std::to_string(pid) + ".alv");
  EXPECT_TRUE(fs::exists(tmp));
  EXPECT_FALSE(fs::exists(run / "iter_00" / "model.alv"));
  kill(-pid, SIGKILL);
  ASSERT_EQ(waitpid(pid, &st, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(st));
  // The temporary and the lock file through which its (now killed) writer owned it.
  ASSERT_EQ(temporaries_below(run), (std::vector<fs::path>{tmp, tmp.string() + ".lock"}));

  const Result r = run_resume(run);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(temporaries_below(run).empty());
  // The model the resumed run saved is the one the uninterrupted run saved.
  const std::string model = alvinn::read_text_file(run / "iter_00" / "model.alv");
  EXPECT_FALSE(model.empty());
  EXPECT_TRUE(model == alvinn::read_text_file(root_ / "full" / "iter_00" / "model.alv"))
      << "the resumed run's model differs";
}

TEST_F(DaggerCommand, FinishedRunIsNotOverwrittenAndResumeReprintsIt) {
  const Result again = run("dagger --config '" + (root_ / "tiny.toml").string() + "' --out '" +
                               (root_ / "full").string() + "'",
                           root_ / "again.log");
  EXPECT_NE(again.code, 0);
  EXPECT_NE(again.output.find("finished run"), std::string::npos) << again.output;
  const Result resumed = run_resume(root_ / "full");
  EXPECT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("DAgger cnn"), std::string::npos) << resumed.output;
}

// The MLP's own DAgger round (mlp_dagger_iterations): on the finished tiny run's iterations
// (copied, then resumed with the MLP switched on), the round's model drives with beta = 0,
// the expert labels, and the final MLP trains on the aggregate plus the round's episodes.
TEST_F(DaggerCommand, MlpDaggerRoundDrivesItselfAndTrainsOnItsOwnEpisodesToo) {
  const fs::path run = root_ / "mlp-round";
  fs::create_directories(run);
  for (const char* it : {"iter_00", "iter_01"})
    fs::copy(root_ / "full" / it, run / it, fs::copy_options::recursive);
  std::string config = std::string("# alvinn dagger experiment (test)\n") + kTinyConfig;
  const std::string off = "mlp = \"\"\n";
  ASSERT_NE(config.find(off), std::string::npos);
  config.replace(config.find(off), off.size(),
                 "mlp = \"mlp:K=6,B=6\"\nmlp_epochs = 2\nmlp_dagger_iterations = 1\n");
  write(run / "config.toml", config);
  const Result r = run_resume(run);
  ASSERT_EQ(r.code, 0) << r.output;
  const fs::path round = run / "mlp" / "round_00";
  EXPECT_TRUE(fs::exists(round / "model.alv"));
  EXPECT_TRUE(fs::exists(run / "mlp" / "model.alv"));
  const auto m = alvinn::datasets::read_manifest(round / "data");
  ASSERT_EQ(m.episodes.size(), 2u);  // per_iteration episodes on the one training scenario
  for (const auto& me : m.episodes) {
    const auto e = alvinn::datasets::read_episode_file(round / "data" / me.file);
    EXPECT_EQ(e.dagger_iteration, 2);  // numbered after DAgger's own two iterations
    EXPECT_EQ(e.beta, 0.0);
    for (std::size_t i = 0; i < e.steps(); ++i) EXPECT_EQ(e.driver_is_expert[i], 0);
  }
  // The final MLP saw DAgger's 4 episodes and the round's 2.
  std::ifstream train(run / "mlp" / "train.json");
  const std::string json(std::istreambuf_iterator<char>(train), {});
  EXPECT_NE(json.find("\"episodes\": 6"), std::string::npos) << json;
}

TEST_F(DaggerCommand, BadConfigFailsListingEveryProblem) {
  write(root_ / "bad.toml",
        "[run]\nworkers = 0\n[dagger]\nbeta = 'often'\n[training]\nepochs = -3\n");
  const Result r = run("dagger --config '" + (root_ / "bad.toml").string() + "' --out '" +
                           (root_ / "bad").string() + "'",
                       root_ / "bad.log");
  EXPECT_EQ(r.code, 1);
  for (const char* p : {"bad.toml", "run.workers", "dagger.beta", "training.epochs"}) {
    EXPECT_NE(r.output.find(p), std::string::npos) << p << " in " << r.output;
  }
  EXPECT_FALSE(fs::exists(root_ / "bad"));
}

TEST_F(DaggerCommand, TrainOnDataWorksAndRejectsCorruptAndForeignEpisodes) {
  const fs::path data = root_ / "full" / "iter_00" / "data";
  const Result ok = run("train --data '" + data.string() + "' --model mlp --epochs 2 --out '" +
                            (root_ / "m.alv").string() + "'",
                        root_ / "train_ok.log");
  EXPECT_EQ(ok.code, 0) << ok.output;
  EXPECT_TRUE(fs::exists(root_ / "m.alv"));

  const auto m = alvinn::datasets::read_manifest(data);
  ASSERT_GE(m.episodes.size(), 2u);
  const fs::path bad = root_ / "corrupt";
  fs::copy(data, bad);
  // Truncated episode (as after a disk failure).
  fs::resize_file(bad / m.episodes[0].file, fs::file_size(bad / m.episodes[0].file) / 2);
  Result r = run("train --data '" + bad.string() + "' --model mlp --epochs 1 --out '" +
                     (root_ / "x.alv").string() + "'",
                 root_ / "train_corrupt.log");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find(m.episodes[0].file), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(root_ / "x.alv"));

  // Foreign file under a counted name: not an HDF5 episode of ours at all.
  const fs::path foreign = root_ / "foreign";
  fs::copy(data, foreign);
  write(foreign / m.episodes[1].file, "this is not an episode\n");
  r = run("train --data '" + foreign.string() + "' --model mlp --epochs 1 --out '" +
              (root_ / "y.alv").string() + "'",
          root_ / "train_foreign.log");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find(m.episodes[1].file), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(root_ / "y.alv"));
}

// Issue 19, item 3: `train --out` replaced any file, an episode of its own training data
// included (the dataset then no longer loaded). It refuses what is not a model file, before
// training, and says so when it replaces a model.
TEST_F(DaggerCommand, TrainNeverReplacesAFileThatIsNotAModel) {
  const fs::path data = root_ / "train-out";
  fs::copy(root_ / "full" / "iter_00" / "data", data);
  const auto m = alvinn::datasets::read_manifest(data);
  ASSERT_FALSE(m.episodes.empty());
  const fs::path episode = data / m.episodes[0].file;
  const std::string before = alvinn::read_text_file(episode);
  const std::string train = "train --data '" + data.string() + "' --model mlp --epochs 1 --out ";
  Result r = run(train + "'" + episode.string() + "'", root_ / "train_over_episode.log");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find(episode.string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not a model file"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("epoch"), std::string::npos) << "it trained first: " << r.output;
  EXPECT_TRUE(alvinn::read_text_file(episode) == before) << "the episode was replaced";

  // A model is replaced, and the command says so.
  const fs::path model = root_ / "twice.alv";
  r = run(train + "'" + model.string() + "'", root_ / "train_once.log");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("replac"), std::string::npos) << r.output;
  r = run(train + "'" + model.string() + "'", root_ / "train_twice.log");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("replac"), std::string::npos) << r.output;
}

// Issue 19, item 4: `dagger --out` into a folder holding a foreign summary.json made that
// folder look like a finished run (after writing config.toml into it). A folder that is not
// empty and not a run is refused, and left as it was.
TEST_F(DaggerCommand, OutIntoAFolderOfOtherFilesIsRefusedAndLeftAsItWas) {
  const fs::path dir = root_ / "foreign-summary";
  fs::create_directories(dir);
  write(dir / "summary.json", "{\"mine\": true}\n");
  const Result r =
      run("dagger --config '" + (root_ / "tiny.toml").string() + "' --out '" + dir.string() + "'",
          root_ / "foreign.log");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("summary.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not empty"), std::string::npos) << r.output;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"summary.json"});
}

// --force replaces a run folder whole: never the folder of the user's own experiment file
// (a config from --print-config carries the run's marker line, so the folder looked like a run).
TEST_F(DaggerCommand, ForceNeverTakesOverTheFolderOfTheConfigFile) {
  const fs::path exp = root_ / "my-experiment";
  fs::create_directories(exp / "scenarios");
  fs::copy_file(root_ / "tiny.toml", exp / "config.toml");
  write(exp / "scenarios" / "mine.toml", "# my scenario\n");
  const Result r = run("dagger --config '" + (exp / "config.toml").string() + "' --out '" +
                           exp.string() + "/' --force",
                       root_ / "inside.log");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("lies inside --out"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(exp / "config.toml"));
  EXPECT_TRUE(fs::exists(exp / "scenarios" / "mine.toml"));
}

TEST_F(DaggerCommand, CollectRecordsExpertWithRecoveryViewsAndAMixture) {
  const fs::path out = root_ / "collected";
  Result r =
      run("collect --scenario oval --policy expert --episodes 1 --length-m 60 --traffic 3 "
          "--recovery --out '" +
              out.string() + "'",
          root_ / "collect1.log");
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("collect --scenario oval --policy '" + (root_ / "full" / "best.alv").string() +
              "' --beta 0.5 --episodes 1 --length-m 60 --traffic 3 --seed 9 --out '" +
              out.string() + "'",
          root_ / "collect2.log");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto m = alvinn::datasets::read_manifest(out);
  ASSERT_EQ(m.episodes.size(), 2u);
  const auto e0 = alvinn::datasets::read_episode_file(out / m.episodes[0].file);
  ASSERT_GT(e0.recovery.count(), 0u);
  // A view shifted to the left is steered back to the right compared with the real frame.
  for (std::size_t v = 0; v < e0.recovery.count(); ++v) {
    const double base =
        e0.expert_curvature_per_m[static_cast<std::size_t>(e0.recovery.source_step[v])];
    if (e0.recovery.shift_m[v] > 0 && e0.recovery.yaw_rad[v] > 0) {
      EXPECT_LT(e0.recovery.expert_curvature_per_m[v], base);
    }
  }
  const auto e1 = alvinn::datasets::read_episode_file(out / m.episodes[1].file);
  EXPECT_EQ(e1.beta, 0.5);
  std::size_t expert = 0;
  for (auto d : e1.driver_is_expert) expert += d;
  EXPECT_GT(expert, 0u);
  EXPECT_LT(expert, e1.steps());
}

namespace collect {

namespace ds = alvinn::datasets;

// A fresh folder for one collect test, removed at the end.
struct Folder {
  Folder() {
    char tmpl[] = "/tmp/alvinn-collect-test-XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~Folder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  fs::path path;
};

std::vector<std::string> collect_args(const fs::path& data, const std::string& scenario, int seed,
                                      int episodes) {
  return {"collect",
          "--scenario",
          scenario,
          "--seed",
          std::to_string(seed),
          "--episodes",
          std::to_string(episodes),
          "--length-m",
          "40",
          "--traffic",
          "2",
          "--workers",
          "1",
          "--out",
          data.string()};
}

Result run_args(const std::vector<std::string>& args, const fs::path& log) {
  std::string line;
  for (const auto& a : args) line += "'" + a + "' ";
  return run(line, log);
}

// (scenario, seed) of every counted episode, checking that each file holds what its entry says.
std::vector<std::pair<std::string, std::uint64_t>> counted(const fs::path& data) {
  std::vector<std::pair<std::string, std::uint64_t>> out;
  for (const auto& e : ds::read_manifest(data).episodes) {
    const auto h = ds::read_episode_header(data / e.file);
    EXPECT_EQ(h.scenario, e.scenario) << e.file;
    EXPECT_EQ(h.seed, e.seed) << e.file;
    out.emplace_back(e.scenario, e.seed);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// True when a process of process group `pgid` is stopped (state T in /proc/PID/stat).
bool group_has_stopped_process(pid_t pgid) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    std::ifstream in(e.path() / "stat");
    std::string line;
    if (!std::getline(in, line)) continue;
    const auto close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    char state = 0;
    long ppid = 0, pgrp = 0;
    rest >> state >> ppid >> pgrp;
    if (pgrp == pgid && state == 'T') return true;
  }
  return false;
}

// Runs collect with `args` until its writer stops before renaming `stop_at` (the worker for
// an episode file, the parent for the manifest), then kills it with its whole process group,
// as a crash at that moment would.
void kill_at(const std::vector<std::string>& args, const fs::path& log,
             const std::string& stop_at) {
  const pid_t pid = spawn(args, log, stop_at);
  ASSERT_GT(pid, 0);
  int st = 0;
  bool stopped = false;
  for (int i = 0; i < 6000 && !stopped; ++i) {  // at most 2 minutes
    if (waitpid(pid, &st, WNOHANG | WUNTRACED) == pid && !WIFSTOPPED(st)) break;
    stopped = group_has_stopped_process(pid);
    if (!stopped) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(-pid, SIGKILL);
  waitpid(pid, &st, 0);
  ASSERT_TRUE(stopped) << "collect ended before writing " << stop_at << ":\n"
                       << alvinn::read_text_file(log);
}

// Issue 19, item 2: after kill -9 while a file was still a temporary, a rerun with another
// scenario and seed adopted the killed run's complete but uncounted episode as its own
// ("1 of 1 episodes already recorded", the manifest saying oval, seed 2), and rerunning the
// original command recorded seed 2 a second time. A leftover is adopted only when it is what
// the rerun would record. Review of issue 19: otherwise it was deleted ("discarding ...") and
// its name reused; it is left as it is now (the other run's rerun adopts it), and the new
// episode takes the next free name.
TEST(Collect, KilledWhileTheManifestWasATemporaryTheRerunsKeepOnlyTheirOwnEpisodes) {
  Folder f;
  const fs::path data = f.path / "data";
  fs::create_directories(data);
  ds::write_manifest(data, ds::Manifest{});  // a dataset already: its next manifest write counts
  kill_at(collect_args(data, "oval", 2, 1), f.path / "a.log", "/data/manifest.json");
  ASSERT_TRUE(fs::exists(data / "episode_000000.h5")) << "the episode was not complete";
  ASSERT_TRUE(ds::read_manifest(data).episodes.empty());
  const std::string left = alvinn::read_text_file(data / "episode_000000.h5");

  Result r = run_args(collect_args(data, "country", 7, 1), f.path / "b.log");
  ASSERT_EQ(r.code, 0) << r.output;
  using Counted = std::vector<std::pair<std::string, std::uint64_t>>;
  EXPECT_EQ(counted(data), (Counted{{"country", 7}})) << r.output;
  ASSERT_TRUE(fs::exists(data / "episode_000000.h5")) << "the other plan's episode was deleted";
  EXPECT_TRUE(alvinn::read_text_file(data / "episode_000000.h5") == left)
      << "the other plan's episode was replaced\n"
      << r.output;

  r = run_args(collect_args(data, "oval", 2, 1), f.path / "a2.log");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(counted(data), (Counted{{"country", 7}, {"oval", 2}})) << r.output;
  EXPECT_NE(r.output.find("adopted"), std::string::npos) << r.output;
  EXPECT_EQ(ds::scan_episode_files(data).size(), 2u) << "an episode was recorded twice";
}

// Review of issue 19: nothing kept two writers out of one dataset folder (each counted what it
// wrote into the same manifest, and one could discard the other's episode). A second collect
// into a folder that a collect is writing fails at once, naming the folder and the process.
TEST(Collect, ASecondCollectIntoAFolderBeingWrittenFailsAtOnceNamingItAndTheOther) {
  Folder f;
  const fs::path data = f.path / "data";
  // The first stops (its worker, before the rename of its episode) while holding the folder.
  const pid_t first =
      spawn(collect_args(data, "oval", 2, 1), f.path / "a.log", "/data/episode_000000.h5");
  ASSERT_GT(first, 0);
  bool stopped = false;
  for (int i = 0; i < 6000 && !stopped; ++i) {  // at most 2 minutes
    stopped = group_has_stopped_process(first);
    if (!stopped) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(stopped) << alvinn::read_text_file(f.path / "a.log");
  const auto t0 = std::chrono::steady_clock::now();
  const Result r = run_args(collect_args(data, "country", 7, 1), f.path / "b.log");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  kill(-first, SIGKILL);
  int st = 0;
  waitpid(first, &st, 0);
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find(data.string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("another process is writing"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("PID " + std::to_string(first)), std::string::npos) << r.output;
  EXPECT_LT(s, 30.0) << "it did not fail at once";
  EXPECT_TRUE(ds::read_manifest(data).episodes.empty()) << r.output;
}

// The same with the kill while an episode file was the temporary, after the first episode of
// two was counted: the rerun of the original command finishes what it started (seed 3)
// instead of recording seed 2 again.
TEST(Collect, KilledWhileAnEpisodeWasATemporaryTheOriginalRerunRecordsNothingTwice) {
  Folder f;
  const fs::path data = f.path / "data";
  kill_at(collect_args(data, "oval", 2, 2), f.path / "a.log", "/data/episode_000001.h5");
  using Counted = std::vector<std::pair<std::string, std::uint64_t>>;
  ASSERT_EQ(counted(data), (Counted{{"oval", 2}}));

  Result r = run_args(collect_args(data, "country", 7, 1), f.path / "b.log");
  ASSERT_EQ(r.code, 0) << r.output;
  r = run_args(collect_args(data, "oval", 2, 2), f.path / "a2.log");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(counted(data), (Counted{{"country", 7}, {"oval", 2}, {"oval", 3}})) << r.output;
  for (const auto& e : fs::directory_iterator(data)) {
    EXPECT_FALSE(alvinn::is_temporary_name(e.path().filename().string())) << e.path();
  }
}

}  // namespace collect

}  // namespace
