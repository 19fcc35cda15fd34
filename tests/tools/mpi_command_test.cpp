// `mpirun -np N alvinn dagger|bench` (issue 18) end to end with the built binary and Debian's
// Open MPI (real SUMO, OSMesa, HDF5, real ranks on this host, oversubscribed at -np 3): the
// ranks give the single-process results (the bench's file byte for byte apart from its
// timestamp; DAgger's datasets, metrics and models), two -np 2 runs give identical models, a
// rank that fails ends the run with its rank and host named, and --resume finishes it.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "common/hash.h"
#include "datasets/episode_file.h"
#include "datasets/manifest.h"
#include "tests/alvinn_binary.h"
#include "tests/tools/tiny_dagger_config.h"

namespace fs = std::filesystem;

namespace {

const std::string kAlvinn = alvinn::testing::alvinn_binary();

// mpirun as root on a 2-core machine: more ranks than cores, no binding (a rank bound to one
// core would hold its worker processes there too). In a sanitized build the ranks run
// without LeakSanitizer (ASAN_OPTIONS=detect_leaks=0; ignored by other builds): Open MPI
// 4.1 leaves ~120 kB allocated at MPI_Finalize, much of it in MCA plugins it has unloaded
// by then, so their stacks cannot be told apart from ours; ASan's memory checks and UBSan stay on,
// and the leak check of every command stays with the single-process command tests.
std::string mpirun(int ranks, const std::string& env = "") {
  return std::string(ALVINN_MPIEXEC) +
         " --allow-run-as-root --oversubscribe --bind-to none -x ASAN_OPTIONS=detect_leaks=0 " +
         env + " -np " + std::to_string(ranks) + " ";
}

const char* const kTinyConfig = alvinn::testing::kTinyDaggerConfig;

using Result = alvinn::testing::CommandResult;

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs a shell command line, its output into `log`.
Result run(const std::string& cmd, const fs::path& log) {
  const int st = std::system((cmd + " > '" + log.string() + "' 2>&1").c_str());
  Result r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.output = read_text(log);
  return r;
}

// A results file without the fields that say when and on how many ranks it ran (the
// unhashed "run" block's creation time and rank count).
std::string without_timestamp(const std::string& text) {
  auto j = nlohmann::json::parse(text);
  j["run"].erase("created_utc");
  j["run"].erase("ranks");
  return j.dump(1);
}

// The rank count a results file records (-1 when it records none).
int ranks_of(const std::string& text) {
  const auto j = nlohmann::json::parse(text);
  return j["run"].value("ranks", -1);
}

// Hash of an episode's recorded content (HDF5 files carry modification times).
std::string content_hash(const fs::path& file) {
  const auto e = alvinn::datasets::read_episode_file(file);
  alvinn::Fnv1a64 h;
  const auto add = [&h](const auto& v) { h.update(v.data(), v.size() * sizeof(v[0])); };
  add(e.frames);
  add(e.expert_curvature_per_m);
  add(e.driver_curvature_per_m);
  add(e.driver_is_expert);
  add(e.x_m);
  add(e.y_m);
  add(e.lateral_offset_m);
  return std::to_string(e.seed) + ":" + std::to_string(h.value());
}

// Every counted episode of a run's iterations, in manifest order: "iter_NN/file" -> content.
std::vector<std::pair<std::string, std::string>> dataset_hashes(const fs::path& run_dir) {
  std::vector<std::pair<std::string, std::string>> h;
  for (int i = 0; fs::exists(run_dir / ("iter_0" + std::to_string(i))); ++i) {
    const std::string it = "iter_0" + std::to_string(i);
    const fs::path dir = run_dir / it / "data";
    if (!fs::exists(dir / "manifest.json")) continue;
    for (const auto& e : alvinn::datasets::read_manifest(dir).episodes)
      h.emplace_back(it + "/" + e.file, content_hash(dir / e.file));
  }
  return h;
}

// A run's evaluation metrics, without what differs between runs (seconds of training).
std::string metrics_of(const fs::path& run_dir) {
  std::string out;
  for (const char* f :
       {"iter_00/validation.json", "iter_01/validation.json", "iter_01/heldout.json"}) {
    out += std::string(f) + "=" + read_text(run_dir / f) + "\n";
  }
  return out;
}

// The bytes of episodes and results rank 0 sent and received, from the summary line (-1 when
// there is none).
long long episode_bytes_of(const std::string& output) {
  const std::string key = "rank 0 sent + received ";
  const auto at = output.find(key);
  if (at == std::string::npos) return -1;
  return std::stoll(output.substr(at + key.size()));
}

// How often `what` occurs in `s`.
int count_of(const std::string& s, const std::string& what) {
  int n = 0;
  for (auto at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

class MpiCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    char tmpl[] = "/tmp/alvinn-mpi-test-XXXXXX";
    root_ = mkdtemp(tmpl);
    std::ofstream(root_ / "tiny.toml") << kTinyConfig;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  static std::string dagger(const std::string& out) {
    return "'" + kAlvinn + "' dagger --config '" + (root_ / "tiny.toml").string() + "' --out '" +
           (root_ / out).string() + "'";
  }
  static fs::path root_;
};
fs::path MpiCommand::root_;

std::string bench(const fs::path& out, int workers) {
  return "'" + kAlvinn + "' bench --suite test-tiny-v1 --policy expert --workers " +
         std::to_string(workers) + " --out '" + out.string() + "'";
}

TEST_F(MpiCommand, BenchOnTwoAndThreeRanksWritesTheSingleProcessResults) {
  const Result one = run(bench(root_ / "b1.json", 1), root_ / "b1.log");
  ASSERT_EQ(one.code, 0) << one.output;
  const Result two = run(mpirun(2) + bench(root_ / "b2.json", 1), root_ / "b2.log");
  ASSERT_EQ(two.code, 0) << two.output;
  const Result three = run(mpirun(3) + bench(root_ / "b3.json", 1), root_ / "b3.log");
  ASSERT_EQ(three.code, 0) << three.output;
  const std::string a = read_text(root_ / "b1.json");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(without_timestamp(a), without_timestamp(read_text(root_ / "b2.json")));
  EXPECT_EQ(without_timestamp(a), without_timestamp(read_text(root_ / "b3.json")));
  // ... and they record the ranks they ran on, and the workers of each.
  EXPECT_EQ(ranks_of(a), 1);
  EXPECT_EQ(ranks_of(read_text(root_ / "b2.json")), 2);
  EXPECT_EQ(ranks_of(read_text(root_ / "b3.json")), 3);
  EXPECT_EQ(nlohmann::json::parse(read_text(root_ / "b3.json"))["run"].value("workers", -1), 1);
  // Progress and the summary come from rank 0 alone: one summary line, and what crossed.
  const auto count = [](const std::string& s, const std::string& what) {
    int n = 0;
    for (auto at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count(three.output, "Driving Score"), 1) << three.output;
  EXPECT_EQ(count(three.output, "MPI: 3 ranks"), 1) << three.output;
  EXPECT_EQ(count(one.output, "MPI:"), 0) << one.output;
}

TEST_F(MpiCommand, DaggerOnRanksGivesTheWorkersRunsDataMetricsAndModels) {
  const Result single = run(dagger("single"), root_ / "single.log");
  ASSERT_EQ(single.code, 0) << single.output;
  const Result a = run(mpirun(2) + dagger("np2a"), root_ / "np2a.log");
  ASSERT_EQ(a.code, 0) << a.output;
  // The second -np 2 run on a shared file system (this host's disk): the episode files go
  // straight to rank 0's folder and only outcomes cross MPI; the results are the same bits.
  const Result b = run(mpirun(2, "-x ALVINN_SHARED_FS=1") + dagger("np2b"), root_ / "np2b.log");
  ASSERT_EQ(b.code, 0) << b.output;
  const Result c = run(mpirun(3) + dagger("np3"), root_ / "np3.log");
  ASSERT_EQ(c.code, 0) << c.output;

  const auto h = dataset_hashes(root_ / "single");
  EXPECT_EQ(h.size(), 4u);
  for (const char* run_dir : {"np2a", "np2b", "np3"}) {
    EXPECT_EQ(dataset_hashes(root_ / run_dir), h) << run_dir;
    EXPECT_EQ(metrics_of(root_ / run_dir), metrics_of(root_ / "single")) << run_dir;
  }
  // Models: identical between the two -np 2 runs (and, each rank training the whole batch
  // on one thread, equal to the single process's).
  for (const char* f : {"iter_00/model.alv", "iter_01/model.alv", "best.alv"}) {
    const std::string m = read_text(root_ / "np2a" / f);
    ASSERT_FALSE(m.empty()) << f;
    EXPECT_EQ(m, read_text(root_ / "np2b" / f)) << f;
    EXPECT_EQ(m, read_text(root_ / "single" / f)) << f;
    EXPECT_EQ(m, read_text(root_ / "np3" / f)) << f;
  }
  EXPECT_TRUE(fs::exists(root_ / "np2a" / "report.md"));
  EXPECT_NE(a.output.find("MPI: 2 ranks"), std::string::npos) << a.output;
  // What crossed MPI: the files' bytes without a shared file system, far less with one.
  EXPECT_EQ(a.output.find("shared file system:"), std::string::npos) << a.output;
  EXPECT_NE(b.output.find("shared file system:"), std::string::npos) << b.output;
  const long long copied = episode_bytes_of(a.output), shared = episode_bytes_of(b.output);
  EXPECT_GT(shared, 0) << b.output;
  EXPECT_LT(shared * 4, copied) << a.output << b.output;
}

// [training] over_ranks: each rank a part of every batch, the gradients gathered in rank order.
// The models depend on the rank count only: two -np 2 runs give the same bits, and the
// gradients that crossed are in the summary.
TEST_F(MpiCommand, TrainingOverRanksGivesIdenticalModelsForARankCount) {
  std::ofstream(root_ / "over.toml") << kTinyConfig << "\n";
  {
    std::string text = read_text(root_ / "over.toml");
    text.replace(text.find("mlp = \"\""), 8, "mlp = \"\"\nover_ranks = true");
    std::ofstream(root_ / "over.toml") << text;
  }
  const auto cmd = [&](const std::string& out) {
    return mpirun(2) + "'" + kAlvinn + "' dagger --config '" + (root_ / "over.toml").string() +
           "' --out '" + (root_ / out).string() + "'";
  };
  const Result a = run(cmd("overa"), root_ / "overa.log");
  ASSERT_EQ(a.code, 0) << a.output;
  const Result b = run(cmd("overb"), root_ / "overb.log");
  ASSERT_EQ(b.code, 0) << b.output;
  for (const char* f : {"iter_00/model.alv", "iter_01/model.alv", "best.alv"}) {
    const std::string m = read_text(root_ / "overa" / f);
    ASSERT_FALSE(m.empty()) << f;
    EXPECT_EQ(m, read_text(root_ / "overb" / f)) << f;
  }
  EXPECT_EQ(a.output.find(" 0 bytes of gradients"), std::string::npos) << a.output;
  EXPECT_NE(a.output.find("bytes of gradients"), std::string::npos) << a.output;
}

TEST_F(MpiCommand, AFailingRankEndsTheRunNamingItAndResumeFinishesIt) {
  // Rank 1 fails at episode 1: the second recording of iteration 0.
  const Result failed =
      run(mpirun(2, "-x ALVINN_TEST_FAIL_RANK=1:1") + dagger("failed"), root_ / "failed.log");
  EXPECT_NE(failed.code, 0) << failed.output;
  EXPECT_NE(failed.output.find("rank 1 (host "), std::string::npos) << failed.output;
  EXPECT_NE(failed.output.find("fails at episode 1"), std::string::npos) << failed.output;
  EXPECT_FALSE(fs::exists(root_ / "failed" / "summary.json"));
  // Rank 0's episode of that recording reached the run folder before the stop.
  EXPECT_EQ(dataset_hashes(root_ / "failed").size(), 1u);

  // Resumed on a shared file system: the other rank reads rank 0's folder there.
  const Result resumed = run(mpirun(2, "-x ALVINN_SHARED_FS=1") + "'" + kAlvinn +
                                 "' dagger --resume '" + (root_ / "failed").string() + "'",
                             root_ / "resumed.log");
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_TRUE(fs::exists(root_ / "failed" / "summary.json"));
  EXPECT_EQ(dataset_hashes(root_ / "failed").size(), 4u);
  // ... and the uninterrupted single process's run (made here when the test runs alone).
  if (!fs::exists(root_ / "single" / "summary.json")) {
    const Result single = run(dagger("single"), root_ / "single.log");
    ASSERT_EQ(single.code, 0) << single.output;
  }
  EXPECT_EQ(dataset_hashes(root_ / "failed"), dataset_hashes(root_ / "single"));
  EXPECT_EQ(metrics_of(root_ / "failed"), metrics_of(root_ / "single"));
  EXPECT_EQ(read_text(root_ / "failed" / "best.alv"), read_text(root_ / "single" / "best.alv"));
}

// Every counted episode of a dataset folder, in manifest order: file -> content.
std::vector<std::pair<std::string, std::string>> folder_hashes(const fs::path& dir) {
  std::vector<std::pair<std::string, std::string>> h;
  for (const auto& e : alvinn::datasets::read_manifest(dir).episodes)
    h.emplace_back(e.file, content_hash(dir / e.file));
  return h;
}

// collect over ranks records the single process's episodes; appending to the folder on ranks
// (rank 0's folder copied to the others first) keeps what was there and adds the rest.
TEST_F(MpiCommand, CollectOnRanksRecordsTheSingleProcessEpisodesAndAppends) {
  const auto collect = [&](const std::string& out, int episodes) {
    return "'" + kAlvinn + "' collect --scenario oval --episodes " + std::to_string(episodes) +
           " --length-m 60 --traffic 3 --seed 9 --out '" + (root_ / out).string() + "'";
  };
  const Result one = run(collect("c1", 3), root_ / "c1.log");
  ASSERT_EQ(one.code, 0) << one.output;
  const Result two = run(mpirun(2) + collect("c2", 2), root_ / "c2.log");
  ASSERT_EQ(two.code, 0) << two.output;
  const Result more = run(mpirun(2) + collect("c2", 3), root_ / "c2b.log");
  ASSERT_EQ(more.code, 0) << more.output;
  const auto h = folder_hashes(root_ / "c1");
  ASSERT_EQ(h.size(), 3u);
  EXPECT_EQ(folder_hashes(root_ / "c2"), h);
  EXPECT_NE(more.output.find("2 of 3 episodes already recorded"), std::string::npos) << more.output;
  EXPECT_EQ(more.output.find(" 0 bytes of folder copies"), std::string::npos) << more.output;
}

// ALVINN_SHARED_FS=1: the ranks write their episode files into rank 0's folder themselves and
// only outcomes cross MPI: the single process's episodes. A rank whose files do not arrive
// (the test hook leaves them out, as on a file system that is not shared) stops the run,
// said once, naming the rank that recorded them.
TEST_F(MpiCommand, OnASharedFileSystemTheFilesSkipMpiAndAMissingOneNamesItsRank) {
  const auto collect = [&](const std::string& out) {
    return "'" + kAlvinn + "' collect --scenario oval --episodes 2 --length-m 40 --traffic 2 " +
           "--seed 5 --out '" + (root_ / out).string() + "'";
  };
  const Result one = run(collect("s1"), root_ / "s1.log");
  ASSERT_EQ(one.code, 0) << one.output;
  const Result two = run(mpirun(2, "-x ALVINN_SHARED_FS=1") + collect("s2"), root_ / "s2.log");
  ASSERT_EQ(two.code, 0) << two.output;
  const auto h = folder_hashes(root_ / "s1");
  ASSERT_EQ(h.size(), 2u);
  EXPECT_EQ(folder_hashes(root_ / "s2"), h);
  EXPECT_NE(two.output.find("shared file system:"), std::string::npos) << two.output;

  const Result lost =
      run(mpirun(2, "-x ALVINN_SHARED_FS=1 -x ALVINN_TEST_SHARED_FS_DROP=1") + collect("s3"),
          root_ / "s3.log");
  EXPECT_NE(lost.code, 0) << lost.output;
  EXPECT_EQ(count_of(lost.output, "the episode file that rank 1 (host "), 1) << lost.output;
  EXPECT_NE(lost.output.find("is not there"), std::string::npos) << lost.output;
  EXPECT_NE(lost.output.find("as rank 0 (host "), std::string::npos) << lost.output;
  // Rank 0's own episode is kept.
  EXPECT_TRUE(fs::exists(root_ / "s3"));

  const Result bad = run(mpirun(2, "-x ALVINN_SHARED_FS=yes") + collect("s4"), root_ / "s4.log");
  EXPECT_NE(bad.code, 0) << bad.output;
  EXPECT_NE(bad.output.find("ALVINN_SHARED_FS"), std::string::npos) << bad.output;
}

// The episodes each rank ran, from the summary line ("R: ..., N episodes"); empty without one.
std::vector<int> episodes_per_rank(const std::string& output) {
  std::vector<int> n;
  const auto line = output.find("MPI: ");
  if (line == std::string::npos) return n;
  const std::string text = output.substr(line, output.find('\n', line) - line);
  auto at = text.find("episodes run: ");
  for (int r = 0; at != std::string::npos; ++r) {
    at = text.find(std::to_string(r) + ": ", at);
    if (at == std::string::npos) break;
    const auto e = text.find(" episodes", at);
    if (e == std::string::npos) break;
    n.push_back(std::stoi(text.substr(text.rfind(", ", e) + 2)));
    at = e;
  }
  return n;
}

// Rank 0 hands out episodes to whichever rank is free: with one episode made much longer (the
// test hook), the other rank takes more than its share by index (3 of 6), and the episodes are
// the single process's, bit for bit; likewise with 2 workers per rank on a shared file system.
TEST_F(MpiCommand, AQueueOfUnbalancedEpisodesRecordsTheSingleProcessEpisodes) {
  const auto collect = [&](const std::string& out, int workers) {
    return "'" + kAlvinn + "' collect --scenario oval --episodes 6 --length-m 30 --traffic 2 " +
           "--seed 11 --workers " + std::to_string(workers) + " --out '" + (root_ / out).string() +
           "'";
  };
  const Result one = run(collect("q1", 2), root_ / "q1.log");
  ASSERT_EQ(one.code, 0) << one.output;
  const Result two =
      run(mpirun(2, "-x ALVINN_TEST_SLOW_EPISODE=0:6") + collect("q2", 1), root_ / "q2.log");
  ASSERT_EQ(two.code, 0) << two.output;
  const Result shared =
      run(mpirun(2, "-x ALVINN_TEST_SLOW_EPISODE=0:6 -x ALVINN_SHARED_FS=1") + collect("q3", 2),
          root_ / "q3.log");
  ASSERT_EQ(shared.code, 0) << shared.output;
  const auto h = folder_hashes(root_ / "q1");
  ASSERT_EQ(h.size(), 6u);
  EXPECT_EQ(folder_hashes(root_ / "q2"), h);
  EXPECT_EQ(folder_hashes(root_ / "q3"), h);
  // Rank 0 spent the slow episode's 6 s on it while rank 1 took the next ones.
  const std::vector<int> n = episodes_per_rank(two.output);
  ASSERT_EQ(n.size(), 2u) << two.output;
  EXPECT_EQ(n[0] + n[1], 6) << two.output;
  EXPECT_GE(n[1], 4) << two.output;
  const std::vector<int> m = episodes_per_rank(shared.output);
  ASSERT_EQ(m.size(), 2u) << shared.output;
  EXPECT_EQ(m[0] + m[1], 6) << shared.output;
}

// An error that every rank hits alike (here a model file that is not there) is said once, by
// rank 0, and every rank ends cleanly (no MPI_Abort).
TEST_F(MpiCommand, AnErrorEveryRankHitsIsSaidOnce) {
  const std::string missing = (root_ / "no-such-model.alv").string();
  const Result r = run(mpirun(3) + "'" + kAlvinn + "' bench --suite test-tiny-v1 --policy '" +
                           missing + "' --out '" + (root_ / "nb.json").string() + "'",
                       root_ / "nb.log");
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_EQ(count_of(r.output, "no-such-model.alv"), 1) << r.output;
  EXPECT_EQ(count_of(r.output, "alvinn: error"), 1) << r.output;
  EXPECT_EQ(r.output.find("MPI_ABORT"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("on rank"), std::string::npos) << r.output;
}

TEST_F(MpiCommand, ACommandThatDoesNotRunOnRanksSaysSo) {
  const Result r = run(mpirun(2) + "'" + kAlvinn + "' scenarios", root_ / "scenarios.log");
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("does not run across MPI ranks"), std::string::npos) << r.output;
}

}  // namespace
