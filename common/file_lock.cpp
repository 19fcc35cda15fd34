#include "common/file_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <utility>
#include <vector>

#include "common/error.h"
#include "common/text_file.h"

namespace fs = std::filesystem;

namespace alvinn {
namespace {

// Every FileLock of this process that holds a descriptor, for close_inherited_file_locks().
std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}
std::vector<FileLock*>& registry() {
  static std::vector<FileLock*> r;
  return r;
}
void enrol(FileLock* l) {
  std::lock_guard<std::mutex> g(registry_mutex());
  registry().push_back(l);
}
void withdraw(FileLock* l) {
  std::lock_guard<std::mutex> g(registry_mutex());
  auto& r = registry();
  r.erase(std::remove(r.begin(), r.end(), l), r.end());
}

std::string host_name() {
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  return host;
}

// The lock file's line (at most 4 KiB of it).
std::string read_fd(int fd) {
  char buf[4096];
  const ssize_t n = ::pread(fd, buf, sizeof buf, 0);
  std::string s = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  while (!s.empty() && (s.back() == '\n' || s.back() == '\0')) s.pop_back();
  return s;
}

// True while `fd` is still the file at `file`: a holder that released it unlinked it, and
// whoever waited on that inode must start again on a new one.
bool still_linked(int fd, const fs::path& file) {
  struct stat a {
  }, b{};
  return ::fstat(fd, &a) == 0 && ::stat(file.c_str(), &b) == 0 && a.st_dev == b.st_dev &&
         a.st_ino == b.st_ino;
}

// Locks `file` (creating it when `create`); -1 when `wait` is false and another holds it, or
// when `create` is false and the file is missing.
int lock(const fs::path& file, bool wait, bool create, std::string* held_by) {
  for (;;) {
    const int fd = ::open(file.c_str(), O_RDWR | O_CLOEXEC | (create ? O_CREAT : 0), 0644);
    if (fd < 0) {
      if (!create) return -1;
      throw Error(file.string(),
                  std::string("cannot create the lock file: ") + std::strerror(errno));
    }
    int rc;
    do rc = ::flock(fd, LOCK_EX | (wait ? 0 : LOCK_NB));
    while (rc != 0 && errno == EINTR);
    if (rc != 0) {
      const int err = errno;
      if (held_by) *held_by = read_fd(fd);
      ::close(fd);
      if (err == EWOULDBLOCK) return -1;
      throw Error(file.string(), std::string("cannot lock: ") + std::strerror(err));
    }
    if (still_linked(fd, file)) return fd;
    ::close(fd);
    if (!create) return -1;
  }
}

// Writes `holder` as the lock file's one line.
void write_holder(int fd, const fs::path& file, const std::string& holder) {
  const std::string line = holder + "\n";
  if (::ftruncate(fd, 0) != 0 ||
      ::pwrite(fd, line.data(), line.size(), 0) != static_cast<ssize_t>(line.size()))
    throw Error(file.string(), std::string("cannot write the lock file: ") + std::strerror(errno));
}

}  // namespace

FileLock::FileLock(fs::path path, int fd, std::string text)
    : path_(std::move(path)), fd_(fd), text_(std::move(text)), pid_(::getpid()) {
  enrol(this);
}

void close_inherited_file_locks() {
  // No mutex: the child has one thread, and the parent's other threads were not copied.
  for (FileLock* l : registry()) l->close_in_child();
}

void FileLock::close_in_child() {
  if (fd_ >= 0 && pid_ != ::getpid()) ::close(std::exchange(fd_, -1));
}

std::string this_process_text() {
  return "PID " + std::to_string(::getpid()) + " on " + host_name();
}

bool holder_is_gone(const std::string& holder) {
  const std::size_t at = holder.rfind("PID ");
  if (at == std::string::npos) return false;
  char* end = nullptr;
  const long pid = std::strtol(holder.c_str() + at + 4, &end, 10);
  return pid > 0 && std::string(end) == " on " + host_name() && !process_is_running(pid);
}

FileLock FileLock::acquire(const fs::path& file, const std::string& holder) {
  const int fd = lock(file, true, true, nullptr);
  FileLock l(file, fd, holder);
  write_holder(fd, file, holder);
  return l;
}

std::optional<FileLock> FileLock::try_acquire(const fs::path& file, const std::string& holder,
                                              std::string* held_by) {
  const int fd = lock(file, false, true, held_by);
  if (fd < 0) return std::nullopt;
  FileLock l(file, fd, holder);
  write_holder(fd, file, holder);
  return l;
}

std::optional<FileLock> FileLock::take_abandoned(const fs::path& file,
                                                 std::string_view text_prefix) {
  try {
    const int fd = lock(file, false, false, nullptr);
    if (fd < 0) return std::nullopt;
    std::string text = read_fd(fd);
    if (!text.starts_with(text_prefix)) {
      ::close(fd);
      return std::nullopt;
    }
    return FileLock(file, fd, std::move(text));
  } catch (const Error&) {
    return std::nullopt;
  }
}

FileLock::FileLock(FileLock&& other) noexcept
    : path_(std::move(other.path_)),
      fd_(std::exchange(other.fd_, -1)),
      text_(std::move(other.text_)),
      pid_(other.pid_) {
  enrol(this);
}

FileLock::~FileLock() {
  withdraw(this);
  if (fd_ < 0) return;
  // Unlinked while still held, so that a waiter on this inode sees it gone and starts again.
  if (pid_ == ::getpid()) ::unlink(path_.c_str());
  ::close(fd_);
}

}  // namespace alvinn
