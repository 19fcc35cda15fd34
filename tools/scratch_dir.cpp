#include "tools/scratch_dir.h"

#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>

#include "common/error.h"
#include "common/text_file.h"

namespace fs = std::filesystem;

namespace alvinn::tools {
namespace {

constexpr std::string_view kPrefix = "alvinn-";

// The PID in "alvinn-PURPOSE-PID-XXXXXX", or -1 for any other name.
long owner_pid(const std::string& name) {
  if (!name.starts_with(kPrefix) || name.size() < kPrefix.size() + 9) return -1;
  const std::size_t suffix = name.size() - 7;  // "-XXXXXX" from mkdtemp
  if (name[suffix] != '-') return -1;
  const std::size_t dash = name.rfind('-', suffix - 1);
  if (dash == std::string::npos || dash < kPrefix.size()) return -1;
  const std::string digits = name.substr(dash + 1, suffix - dash - 1);
  if (digits.empty() || digits.size() > 9 ||
      digits.find_first_not_of("0123456789") != std::string::npos)
    return -1;
  return std::stol(digits);
}

// The guard: waits for end of file on `fd` (every copy of the write end closed: the command
// and its workers are gone), removes `dir`, exits. Runs in a child forked from a
// single-threaded process.
[[noreturn]] void guard_main(int fd, const std::string& dir) {
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) signal(s, SIG_IGN);
  // Hold nothing of the command's: no terminal, no pipes a caller waits on, no lock files
  // (common/file_lock.h: a staging folder's or a dataset's lock would outlive the command).
  const int null = open("/dev/null", O_RDWR);
  for (int std_fd : {0, 1, 2}) dup2(null, std_fd);
  if (fd != 3) {
    dup2(fd, 3);
    fd = 3;
  }
  close_range(4, ~0U, 0);
  char c;
  while (read(fd, &c, 1) != 0) {
    if (errno != EINTR) break;
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  _exit(0);
}

}  // namespace

int remove_stale_scratch_dirs(const fs::path& temp_dir) {
  int removed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(temp_dir, ec), end; !ec && it != end; it.increment(ec)) {
    const long pid = owner_pid(it->path().filename().string());
    if (pid <= 0 || pid == getpid()) continue;
    if (process_is_running(pid)) continue;  // still running
    std::error_code rm;
    if (fs::remove_all(it->path(), rm) > 0) ++removed;
  }
  return removed;
}

ScratchDir::ScratchDir(const std::string& purpose) {
  std::error_code ec;
  const fs::path temp = fs::temp_directory_path(ec);
  if (ec) throw Error("TMPDIR", "no temporary folder: " + ec.message());
  remove_stale_scratch_dirs(temp);
  std::string tmpl =
      (temp / (std::string(kPrefix) + purpose + "-" + std::to_string(getpid()) + "-XXXXXX"))
          .string();
  if (!mkdtemp(tmpl.data())) throw Error(tmpl, "cannot create a temporary folder");
  path_ = tmpl;
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    fs::remove_all(path_, ec);
    throw Error(path_, "cannot make the scratch folder's guard (pipe)");
  }
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[1]);
    guard_main(fds[0], path_);
  }
  close(fds[0]);
  if (pid < 0) {
    close(fds[1]);
    fs::remove_all(path_, ec);
    throw Error(path_, "cannot make the scratch folder's guard (fork)");
  }
  guard_ = pid;
  guard_fd_ = fds[1];
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
  close(guard_fd_);
  // The folder is gone already; the guard would wait for every copy of its pipe, and a
  // forked process that still holds one must not keep this command from ending.
  kill(guard_, SIGKILL);
  int status = 0;
  while (waitpid(guard_, &status, 0) < 0 && errno == EINTR) {
  }
}

}  // namespace alvinn::tools
