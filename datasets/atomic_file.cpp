#include "datasets/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

#include "common/error.h"

namespace alvinn::datasets {

namespace fs = std::filesystem;

namespace {
std::string errno_text() { return std::strerror(errno); }

// Opens and fsyncs a file or directory; false with errno set on failure.
bool fsync_path(const fs::path& p, bool directory) {
  const int fd = ::open(p.c_str(), (directory ? O_DIRECTORY : 0) | O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  const int saved = errno;
  ::close(fd);
  errno = saved;
  return ok;
}
}  // namespace

fs::path temporary_path(const fs::path& target) {
  return fs::path(target.string() + ".tmp-" + std::to_string(::getpid()));
}

void commit_temporary(const fs::path& tmp, const fs::path& target) {
  auto fail = [&](const std::string& what) {
    const std::string text = what + ": " + errno_text();
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw Error(target.string(), text);
  };
  if (!fsync_path(tmp, false)) fail("cannot fsync the temporary file");
  if (::rename(tmp.c_str(), target.c_str()) != 0) fail("cannot rename the temporary file");
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fsync_path(dir, true))
    throw Error(target.string(), "cannot fsync its directory: " + errno_text());
}

void write_file_atomically(const fs::path& target, std::string_view bytes) {
  const fs::path tmp = temporary_path(target);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(target.string(), "cannot create " + tmp.string() + ": " + errno_text());
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string text = errno_text();
      ::close(fd);
      std::error_code ignored;
      fs::remove(tmp, ignored);
      throw Error(target.string(), "cannot write: " + text);
    }
    done += size_t(n);
  }
  ::close(fd);
  commit_temporary(tmp, target);
}

int remove_stale_temporaries(const fs::path& dir) {
  std::error_code ec;
  int removed = 0;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const size_t at = name.rfind(".tmp-");
    if (at == std::string::npos) continue;
    const std::string pid_text = name.substr(at + 5);
    if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    const long pid = std::stol(pid_text);
    if (pid == ::getpid()) continue;
    if (::kill(pid_t(pid), 0) == 0 || errno == EPERM) continue;  // writer still alive
    std::error_code rm;
    if (fs::remove(it->path(), rm)) ++removed;
  }
  return removed;
}

}  // namespace alvinn::datasets
