#include "datasets/manifest.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/text_file.h"
#include "datasets/episode_file.h"
#include "tests/datasets/test_util.h"

namespace alvinn::datasets {
namespace {

namespace fs = std::filesystem;
using testing::make_episode;
using testing::TempDir;

TEST(Manifest, WriterCountsEpisodesInOrder) {
  TempDir dir;
  DatasetWriter w(dir.path() / "data");
  EXPECT_EQ(w.add(make_episode(10, 1)).file, "episode_000000.h5");
  EXPECT_EQ(w.add(make_episode(20, 2)).file, "episode_000001.h5");
  const Manifest m = read_manifest(dir.path() / "data");
  ASSERT_EQ(m.episodes.size(), 2u);
  EXPECT_EQ(m.total_steps(), 30u);
  EXPECT_EQ(m.episodes[1].seed, 2u);
  EXPECT_EQ(m.episodes[1].dagger_iteration, 2);
  EXPECT_EQ(m.episodes[1].bytes, fs::file_size(dir.path() / "data" / "episode_000001.h5"));
  EXPECT_TRUE(verify_dataset(dir.path() / "data", true).empty());
}

TEST(Manifest, ReopenedWriterContinuesNumberingAndSameNameReplaces) {
  TempDir dir;
  { DatasetWriter(dir.path()).add(make_episode(5)); }
  DatasetWriter w(dir.path());
  EXPECT_EQ(w.manifest().episodes.size(), 1u);
  EXPECT_EQ(w.next_name(), "episode_000001.h5");
  w.add(make_episode(7), "iter0_seed3.h5");
  w.add(make_episode(8), "iter0_seed3.h5");
  const Manifest m = read_manifest(dir.path());
  ASSERT_EQ(m.episodes.size(), 2u);
  EXPECT_EQ(m.episodes[1].steps, 8u);
}

TEST(Manifest, UnlistedFilesAndTemporariesDoNotCount) {
  TempDir dir;
  const fs::path tmp = dir.path() / "episode_000009.tmp-99999999.h5";
  {
    DatasetWriter w(dir.path());
    w.add(make_episode(5));
    write_episode_file(dir.path() / "stray.h5", make_episode(3));
    // A writer killed mid-write: its temporary and lock file stay, its lock goes with it.
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      FileLock owner = own_temporary(tmp);
      std::ofstream(tmp) << "partial";
      ::_exit(0);
    }
    ASSERT_EQ(::waitpid(child, nullptr, 0), child);
    EXPECT_EQ(read_manifest(dir.path()).episodes.size(), 1u);
    EXPECT_EQ(scan_episode_files(dir.path()),
              (std::vector<std::string>{"episode_000000.h5", "stray.h5"}));
  }
  // A reopened writer removes the dead writer's temporary and skips names on disk.
  DatasetWriter again(dir.path());
  EXPECT_FALSE(fs::exists(tmp));
  EXPECT_EQ(again.adopt("stray.h5").steps, 3u);
  EXPECT_EQ(read_manifest(dir.path()).episodes.size(), 2u);
}

// Review of issue 19: nothing kept two writers out of one dataset folder. The second fails
// at once, naming the folder and the process that writes it; when the first ends, it may.
TEST(Manifest, ASecondWriterOfAFolderIsRefusedNamingTheFolderAndTheOther) {
  TempDir dir;
  const fs::path data = dir.path() / "data";
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(ready[0]);
    DatasetWriter w(data);
    (void)!::write(ready[1], "x", 1);
    ::pause();
    ::_exit(0);
  }
  ::close(ready[1]);
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  ::close(ready[0]);
  try {
    DatasetWriter second(data);
    ADD_FAILURE() << "a second writer of " << data << " was let in";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(data.string()), std::string::npos) << m;
    EXPECT_NE(m.find("PID " + std::to_string(child)), std::string::npos) << m;
  }
  ::kill(child, SIGKILL);  // a killed writer's lock goes with it
  ::waitpid(child, nullptr, 0);
  DatasetWriter after(data);
  EXPECT_EQ(after.manifest().episodes.size(), 0u);
}

TEST(Manifest, VerifyFindsMissingAndChangedFiles) {
  TempDir dir;
  DatasetWriter w(dir.path());
  w.add(make_episode(5));
  w.add(make_episode(6));
  fs::remove(dir.path() / "episode_000000.h5");
  {
    std::fstream f(dir.path() / "episode_000001.h5",
                   std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x42');
  }
  const auto problems = verify_dataset(dir.path(), true);
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_NE(problems[0].find("missing"), std::string::npos);
  EXPECT_NE(problems[1].find("hash"), std::string::npos);
}

TEST(Manifest, BadManifestsAreRejectedNamingTheFile) {
  TempDir dir;
  const fs::path m = dir.path() / kManifestName;
  EXPECT_THROW(read_manifest(dir.path() / "absent"), Error);
  try {
    read_manifest(dir.path());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(m.string() + ": missing manifest"), std::string::npos);
  }
  for (const char* text : {"{not json", R"({"format": "other"})",
                           R"({"format": "alvinn-dataset", "format_version": 7, "episodes": []})",
                           R"({"format": "alvinn-dataset", "format_version": 1,
                               "episodes": [{"file": "a.h5"}]})"}) {
    std::ofstream(m) << text;
    try {
      read_manifest(dir.path());
      ADD_FAILURE() << text;
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind(m.string() + ": ", 0), 0u) << e.what();
    }
  }
}

// Issue 19, item 1: a manifest's file names become paths inside the dataset folder, so each
// must stay one plain name; every entry's problems are reported at once.
TEST(Manifest, EpisodeFileNamesMustStayNamesInTheFolder) {
  TempDir dir;
  const fs::path m = dir.path() / kManifestName;
  const std::string entry = R"("steps": 1, "scenario": "s", "seed": 1, "dagger_iteration": 0,
                               "beta": 1, "bytes": 1, "fnv1a64": "0123456789abcdef"})";
  std::ofstream(m) << R"({"format": "alvinn-dataset", "format_version": 1, "episodes": [)"
                   << R"({"file": "/etc/passwd", )" << entry << ", "
                   << R"({"file": "../../x.h5", )" << entry << "]}";
  try {
    read_manifest(dir.path());
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("episodes[0]: file '/etc/passwd' is not a plain name"), std::string::npos)
        << msg;
    EXPECT_NE(msg.find("episodes[1]: file '../../x.h5' is not a plain name"), std::string::npos)
        << msg;
  }
}

// A writer process killed with SIGKILL at a random moment, many times over, never leaves
// a counted episode that is incomplete, nor a manifest that does not parse.
TEST(Manifest, KilledWriterLeavesNoCountedPartialEpisode) {
  TempDir dir;
  const fs::path data = dir.path() / "data";
  // Calibrate: how long one episode write takes here (fsyncs make it machine-dependent).
  const auto t0 = std::chrono::steady_clock::now();
  { DatasetWriter(dir.path() / "calibrate").add(make_episode(250)); }
  const auto write_us =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0)
          .count();
  { DatasetWriter w(data); }
  std::mt19937 rng(12345);
  // Kill within the first few writes after the child is ready.
  std::uniform_int_distribution<long> delay_us(0, std::max<long>(1000, 4 * write_us));
  size_t last_count = 0;
  int interrupted = 0;  // rounds killed in the middle of a write (a temporary is left)
  for (int round = 0; round < 8; ++round) {
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::close(ready[0]);
      try {
        DatasetWriter w(data);
        const Episode episodes[2] = {make_episode(200, 1), make_episode(300, 2)};
        const char go = 1;
        if (::write(ready[1], &go, 1) != 1) ::_exit(4);
        for (int i = 0;; ++i) w.add(episodes[i % 2]);
      } catch (...) {
      }
      ::_exit(3);
    }
    ::close(ready[1]);
    char go = 0;
    ASSERT_EQ(::read(ready[0], &go, 1), 1);
    ::close(ready[0]);
    ::usleep(useconds_t(delay_us(rng)));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "writer ended by itself";
    for (const auto& f : fs::directory_iterator(data))
      if (is_temporary_name(f.path().filename().string())) {
        ++interrupted;
        break;
      }
    const Manifest m = read_manifest(data);  // must parse
    EXPECT_GE(m.episodes.size(), last_count);
    last_count = m.episodes.size();
    for (const auto& e : m.episodes) {
      const Episode back = read_episode_file(data / e.file);
      EXPECT_EQ(back.steps(), e.steps);
      EXPECT_EQ(fs::file_size(data / e.file), e.bytes);
    }
    EXPECT_TRUE(verify_dataset(data, true).empty());
  }
  EXPECT_GT(interrupted, 0) << "no kill landed inside a write: the test proved nothing";
  // A new writer cleans the leftovers of the killed ones.
  DatasetWriter w(data);
  for (const auto& f : fs::directory_iterator(data))
    EXPECT_FALSE(is_temporary_name(f.path().filename().string())) << f.path();
}

}  // namespace
}  // namespace alvinn::datasets
