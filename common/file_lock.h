#pragma once
// Lock files: an flock(2) on a small file, held by an open file for as long as its holder
// lives. The kernel releases it when the holder ends however it ends (kill -9 included), so
// "its owner is gone" is a question the lock answers, not a guess from a PID that may belong
// to another host, another container or a new process. Used to own temporaries
// (common/text_file.h) and to keep one writer per dataset folder (drive/episodes/rollout.h).
// The file holds one line saying who holds it (for messages); it is unlinked on release.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace alvinn {

class FileLock {
 public:
  // Creates `file` if needed and locks it, waiting while another holds it; then writes
  // `holder` (one line) into it. Throws alvinn::Error(file, problem) when it cannot be made.
  static FileLock acquire(const std::filesystem::path& file, const std::string& holder);

  // The same without waiting: std::nullopt when another process holds the lock, with what
  // it wrote into the file in `*held_by` (when given).
  static std::optional<FileLock> try_acquire(const std::filesystem::path& file,
                                             const std::string& holder,
                                             std::string* held_by = nullptr);

  // Takes the lock of an existing `file` without waiting and without creating it or writing
  // to it (a clean-up's test of "is its owner gone"): std::nullopt when the file is missing,
  // its lock is held, or what its last holder wrote does not start with `text_prefix` (then
  // the file is not one of ours and is left as it is). text() says what the holder wrote.
  static std::optional<FileLock> take_abandoned(const std::filesystem::path& file,
                                                std::string_view text_prefix);

  FileLock(FileLock&& other) noexcept;
  FileLock& operator=(FileLock&&) = delete;
  FileLock(const FileLock&) = delete;
  // Unlinks the file and releases the lock. In a forked child (which shares the lock while it
  // lives) it only closes the child's copy: the file stays its parent's.
  ~FileLock();

  // In a forked child: closes the child's copy of the descriptor (close_inherited_file_locks).
  void close_in_child();

  // What the file said when it was taken (take_abandoned) or what this holder wrote.
  const std::string& text() const { return text_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  FileLock(std::filesystem::path path, int fd, std::string text);
  std::filesystem::path path_;
  int fd_ = -1;
  std::string text_;
  long pid_ = 0;  // the process that took the lock
};

// "PID N on HOST": who this process is, for a lock file's line.
std::string this_process_text();

// Whether a lock file's line ending in this_process_text() names a process of this host that
// has ended (process_is_running): its lock, if still held, is held by its children on their
// way out. False for another host's process or a line in another form.
bool holder_is_gone(const std::string& holder);

// In a child just forked (without exec) that may outlive its parent — a rollout worker —
// closes the child's copies of the parent's lock files. An flock is held while any copy of
// its descriptor is open, so without this a killed command's workers, which die a moment
// after it, kept its dataset locked and a rerun right after was refused (seen in CI). The
// locks stay the parent's; the child's FileLock objects become empty. Call it while the child
// has one thread (right after fork).
void close_inherited_file_locks();

}  // namespace alvinn
