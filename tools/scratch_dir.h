#pragma once
// A private scratch folder under the system temp dir (built networks, generated routes),
// TMPDIR/alvinn-PURPOSE-PID-XXXXXX, removed with everything in it when the command that made
// it ends, however it ends:
// - normally or by an exception: by the destructor;
// - killed (kill -9, SIGTERM, SIGINT, a crash): by a small guard process forked when the
//   folder is made; it ignores SIGINT, SIGTERM and SIGHUP, waits until the command and its
//   workers (which die with it, drive/episodes/workers.h) are gone, removes the folder and
//   exits;
// - killed together with its guard (kill -9 of the whole process group, a machine that went
//   down): by the next command that makes a scratch folder, which removes every
//   alvinn-*-PID-* folder whose process no longer runs.

#include <sys/types.h>

#include <filesystem>
#include <string>

namespace alvinn::tools {

class ScratchDir {
 public:
  // Creates the folder and its guard (after removing stale ones). Forks: make it before any
  // thread starts. Throws alvinn::Error when the folder cannot be made.
  explicit ScratchDir(const std::string& purpose);
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int guard_fd_ = -1;  // write end of the guard's pipe: its end of file means "we are gone"
  pid_t guard_ = -1;
};

// Removes the scratch folders in `temp_dir` (alvinn-*-PID-XXXXXX) whose process no longer
// runs; returns how many. Never throws.
int remove_stale_scratch_dirs(const std::filesystem::path& temp_dir);

}  // namespace alvinn::tools
