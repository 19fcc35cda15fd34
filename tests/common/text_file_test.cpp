// Text files and atomic writes: round trips, the one temporary naming, the stale-file
// clean-up that finds every writer's leftovers, and a writer killed (kill -9) while its
// temporary exists, stopped there deterministically by the documented test hook.
#include "common/text_file.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include "common/error.h"

namespace fs = std::filesystem;

namespace alvinn {
namespace {

class TextFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::path(ALVINN_BINARY_DIR) / "test-scratch" / ("text_file-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

// What a writer killed while writing `tmp` leaves: the temporary and its lock file, written by
// a real process (own_temporary) that then ends without cleaning up (as kill -9 would).
void leave_dead_writers_temporary(const fs::path& tmp) {
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    FileLock owner = own_temporary(tmp);
    std::ofstream(tmp) << "partial";
    ::_exit(0);  // no destructors: the lock file stays, its lock goes with the process
  }
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);
}

TEST_F(TextFile, WritesAtomicallyAndReadsBack) {
  write_file_atomically(dir_ / "a.json", std::string_view("{\"x\": 1}\n"));
  EXPECT_EQ(read_text_file(dir_ / "a.json"), "{\"x\": 1}\n");
  const std::uint8_t bytes[] = {0, 1, 2, 255};
  write_file_atomically(dir_ / "a.json", std::span<const std::uint8_t>(bytes));
  EXPECT_EQ(read_text_file(dir_ / "a.json"), std::string("\0\1\2\xff", 4));
  copy_file_atomically(dir_ / "a.json", dir_ / "b.bin");
  EXPECT_EQ(read_text_file(dir_ / "b.bin"), read_text_file(dir_ / "a.json"));
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_FALSE(is_temporary_name(e.path().filename().string())) << e.path();
}

TEST_F(TextFile, FailuresNameTheFile) {
  EXPECT_THROW(read_text_file(dir_ / "missing.txt"), Error);
  try {
    write_file_atomically(dir_ / "no" / "such" / "f.txt", std::string_view("x"));
    FAIL() << "wrote into a missing folder";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("f.txt"), std::string::npos) << e.what();
  }
  EXPECT_THROW(copy_file_atomically(dir_ / "missing.bin", dir_ / "c.bin"), Error);
  EXPECT_FALSE(fs::exists(dir_ / "c.bin"));
}

TEST_F(TextFile, TemporariesKeepTheExtensionAndAreRecognised) {
  const std::string pid = std::to_string(::getpid());
  EXPECT_EQ(temporary_path(dir_ / "model.alv"), dir_ / ("model.tmp-" + pid + ".alv"));
  EXPECT_EQ(temporary_path(dir_ / "network.net.xml"), dir_ / ("network.net.tmp-" + pid + ".xml"));
  EXPECT_EQ(temporary_path(dir_ / "README"), dir_ / ("README.tmp-" + pid));
  for (const char* yes : {"model.tmp-12.alv", "manifest.tmp-3.json", "README.tmp-77",
                          "episode_000009.h5.tmp-99999999", "e.tmp-5.mp4"})
    EXPECT_TRUE(is_temporary_name(yes)) << yes;
  for (const char* no : {"model.alv", "tmp-12.alv", "model.tmp-.alv", "model.tmp-12x.alv", "a.tmp",
                         "best.alv.tmp", ".tmp-12"})
    EXPECT_FALSE(is_temporary_name(no)) << no;
}

TEST_F(TextFile, StaleCleanupRemovesDeadWritersLeftoversOnly) {
  // This process's own temporary stays (its lock is held); so does a file that is not one.
  const fs::path own = dir_ / ("live.tmp-" + std::to_string(::getpid()) + ".alv");
  const FileLock owner = own_temporary(own);
  std::ofstream(own) << "partial";
  std::ofstream(dir_ / "keep.alv") << "mine";
  for (const char* name : {"model.tmp-99999999.alv", "x.tmp-99999998", "old.h5.tmp-99999997"})
    leave_dead_writers_temporary(dir_ / name);
  fs::create_directories(dir_ / "iter_00" / "data");
  leave_dead_writers_temporary(dir_ / "iter_00" / "data" / "manifest.tmp-99999996.json");
  EXPECT_EQ(remove_stale_temporaries(dir_), 3);
  EXPECT_TRUE(fs::exists(own));
  EXPECT_TRUE(fs::exists(dir_ / "keep.alv"));
  EXPECT_FALSE(fs::exists(dir_ / "model.tmp-99999999.alv.lock"));
  EXPECT_TRUE(fs::exists(dir_ / "iter_00" / "data" / "manifest.tmp-99999996.json"));
  EXPECT_EQ(remove_stale_temporaries(dir_, /*recursive=*/true), 1);
  EXPECT_EQ(remove_stale_temporaries(dir_ / "missing"), 0);
  // A lock file whose temporary was already renamed (killed between the two) goes too.
  leave_dead_writers_temporary(dir_ / "y.tmp-99999995.json");
  fs::remove(dir_ / "y.tmp-99999995.json");
  EXPECT_EQ(remove_stale_temporaries(dir_), 0);
  EXPECT_FALSE(fs::exists(dir_ / "y.tmp-99999995.json.lock"));
}

// A killed run's workers are orphans that stay zombies until the init process reaps them
// (1-2 s in this project's containers): a zombie holds no files, so no locks, and its
// temporaries are stale at once.
TEST_F(TextFile, AZombieWriterCountsAsGoneAndItsTemporaryIsRemoved) {
  const std::string name = "episode_000001.tmp-" + std::to_string(::getpid() + 1) + ".h5";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    FileLock owner = own_temporary(dir_ / name);
    std::ofstream(dir_ / name) << "partial";
    ::_exit(0);
  }
  siginfo_t info{};  // wait until it is a zombie, without reaping it
  ASSERT_EQ(::waitid(P_PID, static_cast<id_t>(child), &info, WEXITED | WNOWAIT), 0);
  EXPECT_EQ(::kill(child, 0), 0) << "a zombie still answers kill(pid, 0)";
  EXPECT_FALSE(process_is_running(child));
  EXPECT_TRUE(process_is_running(::getpid()));
  EXPECT_FALSE(process_is_running(99999999));
  EXPECT_EQ(remove_stale_temporaries(dir_), 1);
  EXPECT_FALSE(fs::exists(dir_ / name));
  ::waitpid(child, nullptr, 0);
}

// Review of issue 19: the clean-up decided "the writer is gone" from the PID in the name. A
// live writer in another process (another host or container sharing the folder, where that
// PID means nothing here) lost its temporary, and a user's own file or folder that merely
// looks like a temporary was deleted. Ownership is the lock on TEMPORARY.lock.
TEST_F(TextFile, ALiveWritersTemporaryIsKeptWhateverThePidInItsName) {
  const fs::path tmp = dir_ / "model.tmp-99999999.alv";  // a PID that runs nowhere here
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(ready[0]);
    FileLock owner = own_temporary(tmp);
    std::ofstream(tmp) << "being written";
    (void)!::write(ready[1], "x", 1);
    ::pause();
    ::_exit(0);
  }
  ::close(ready[1]);
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  ::close(ready[0]);
  EXPECT_EQ(remove_stale_temporaries(dir_), 0);
  EXPECT_FALSE(remove_if_abandoned(tmp));
  EXPECT_EQ(read_text_file(tmp), "being written");
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  EXPECT_EQ(remove_stale_temporaries(dir_), 1);  // now it is gone
  EXPECT_FALSE(fs::exists(tmp));
  EXPECT_FALSE(fs::exists(tmp.string() + ".lock"));
}

TEST_F(TextFile, AUsersFileOrFolderNamedLikeATemporaryIsNeverDeleted) {
  fs::create_directories(dir_ / "photos.tmp-4242" / "2026");
  std::ofstream(dir_ / "photos.tmp-4242" / "2026" / "a.jpg") << "mine";
  std::ofstream(dir_ / "notes.tmp-99999999.txt") << "mine";
  // Even beside a lock file that is not an alvinn temporary's.
  std::ofstream(dir_ / "notes.tmp-99999999.txt.lock") << "some other program";
  EXPECT_EQ(remove_stale_temporaries(dir_, /*recursive=*/true), 0);
  EXPECT_EQ(read_text_file(dir_ / "photos.tmp-4242" / "2026" / "a.jpg"), "mine");
  EXPECT_EQ(read_text_file(dir_ / "notes.tmp-99999999.txt"), "mine");
  EXPECT_EQ(read_text_file(dir_ / "notes.tmp-99999999.txt.lock"), "some other program");
}

TEST_F(TextFile, WriterKilledWhileItsTemporaryExistsLeavesNothingAfterCleanup) {
  const fs::path target = dir_ / "model.alv";
  write_file_atomically(target, std::string_view("old model"));
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::setenv("ALVINN_TEST_STOP_BEFORE_RENAME", "/model.alv", 1);
    try {
      write_file_atomically(target, std::string_view("new model"));
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(0);
  }
  // The hook stops the child with its temporary complete and the target untouched.
  int st = 0;
  ASSERT_EQ(::waitpid(child, &st, WUNTRACED), child);
  ASSERT_TRUE(WIFSTOPPED(st)) << "the writer did not stop at the hook";
  const fs::path tmp = dir_ / ("model.tmp-" + std::to_string(child) + ".alv");
  EXPECT_TRUE(fs::exists(tmp));
  EXPECT_EQ(read_text_file(tmp), "new model");
  ::kill(child, SIGKILL);
  ASSERT_EQ(::waitpid(child, &st, 0), child);
  EXPECT_TRUE(WIFSIGNALED(st));
  EXPECT_EQ(read_text_file(target), "old model");
  EXPECT_EQ(remove_stale_temporaries(dir_), 1);
  EXPECT_FALSE(fs::exists(tmp));
}

}  // namespace
}  // namespace alvinn
