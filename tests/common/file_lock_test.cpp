// Lock files held by an flock: a forked child that may outlive its parent lets go of the
// parent's locks (close_inherited_file_locks), so a killed command's workers, which die a
// moment after it, do not keep its dataset locked (a rerun right after was refused in CI).
#include "common/file_lock.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace alvinn {
namespace {

namespace fs = std::filesystem;

// Whether another process (a fresh fork) can take `file`'s lock without waiting.
bool another_process_can_take(const fs::path& file) {
  const pid_t p = ::fork();
  if (p == 0) _exit(FileLock::try_acquire(file, "probe") ? 0 : 1);
  int status = 0;
  ::waitpid(p, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// A command (a process that takes `file`'s lock) that forks a worker and is then killed
// (it ends with _exit, running no destructor, as after kill -9). The worker lives on until
// `go_fd` is closed; `close_locks` says whether it calls close_inherited_file_locks() first,
// as a rollout worker does. Returns the worker's PID.
pid_t killed_command_leaving_a_worker(const fs::path& file, bool close_locks, int& go_fd) {
  int go[2], pid[2];
  EXPECT_EQ(::pipe(go), 0);
  EXPECT_EQ(::pipe(pid), 0);
  const pid_t command = ::fork();
  if (command == 0) {
    ::close(go[1]);
    ::close(pid[0]);
    FileLock held = FileLock::acquire(file, "command");
    const pid_t worker = ::fork();
    if (worker == 0) {
      if (close_locks) close_inherited_file_locks();
      const pid_t me = ::getpid();  // said once the close is done
      (void)!::write(pid[1], &me, sizeof me);
      char c;
      (void)!::read(go[0], &c, 1);  // until the test closes its end
      _exit(0);
    }
    (void)worker;
    _exit(0);
  }
  ::close(go[0]);
  ::close(pid[1]);
  pid_t worker = -1;
  EXPECT_EQ(::read(pid[0], &worker, sizeof worker), static_cast<ssize_t>(sizeof worker));
  ::close(pid[0]);
  ::waitpid(command, nullptr, 0);
  go_fd = go[1];
  return worker;
}

TEST(FileLock, AForkedWorkerThatClosesItsInheritedCopiesDoesNotKeepAKilledCommandsLock) {
  const fs::path dir = fs::temp_directory_path() / ("file-lock-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "writer.lock";
  for (bool close_locks : {false, true}) {
    int go = -1;
    const pid_t worker = killed_command_leaving_a_worker(file, close_locks, go);
    // Without the close, the worker's copy keeps the lock; with it, the lock is free.
    EXPECT_EQ(another_process_can_take(file), close_locks) << "close_locks " << close_locks;
    ::close(go);
    while (::kill(worker, 0) == 0) ::usleep(10000);  // the worker is not our child: poll
    EXPECT_TRUE(another_process_can_take(file));
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace alvinn
