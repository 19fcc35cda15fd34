#include "common/text_file.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <system_error>
#include <utility>

#include "common/error.h"

namespace fs = std::filesystem;

namespace alvinn {
namespace {

constexpr std::string_view kMarker = ".tmp-";
constexpr std::string_view kLockSuffix = ".lock";
// The first words of every temporary's lock file.
constexpr std::string_view kLockText = "alvinn temporary";

std::string errno_text() { return std::strerror(errno); }

// Opens and fsyncs a file or folder; false with errno set on failure.
bool fsync_path(const fs::path& p, bool folder) {
  const int fd = ::open(p.c_str(), (folder ? O_DIRECTORY : 0) | O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  const int saved = errno;
  ::close(fd);
  errno = saved;
  return ok;
}

// The PID part of a temporary's name: 1 to 9 digits.
bool is_pid_text(std::string_view pid) {
  return !pid.empty() && pid.size() <= 9 && pid.find_first_not_of("0123456789") == pid.npos;
}

// The PID in a temporary's name, or -1 when the name is not a temporary's.
long temporary_pid(std::string_view name) {
  const std::size_t at = name.rfind(kMarker);
  if (at == std::string_view::npos || at == 0) return -1;
  const std::string_view rest = name.substr(at + kMarker.size());
  const std::size_t digits = rest.find_first_not_of("0123456789");
  const std::string_view pid = rest.substr(0, digits);
  if (!is_pid_text(pid)) return -1;
  if (digits != std::string_view::npos && rest[digits] != '.') return -1;
  return std::stol(std::string(pid));
}

// The one naming rule: a temporary of `target` is PREFIX + PID + SUFFIX.
std::pair<std::string, std::string> temporary_parts(const fs::path& target) {
  const std::string name = target.filename().string();
  const std::string stem = target.stem().string(), ext = target.extension().string();
  return {(stem.empty() ? name : stem) + std::string(kMarker), stem.empty() ? "" : ext};
}

fs::path lock_path(const fs::path& tmp) { return tmp.string() + std::string(kLockSuffix); }

// The test hook of the header comment.
void stop_here_if_asked(const fs::path& target) {
  const char* suffix = std::getenv("ALVINN_TEST_STOP_BEFORE_RENAME");
  if (suffix && *suffix && target.string().ends_with(suffix)) ::raise(SIGSTOP);
}

void remove_quietly(const fs::path& p) {
  std::error_code ignored;
  fs::remove(p, ignored);
}

}  // namespace

std::string read_text_file(const fs::path& path, std::uintmax_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string(), "cannot open");
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > max_bytes) {
    throw Error(path.string(), "is " + std::to_string(size) + " bytes, more than the " +
                                   std::to_string(max_bytes) + " this reader accepts");
  }
  // Read in blocks, so that a file whose size was unknown (a pipe, /dev/zero) stops too.
  std::string text;
  if (!ec) text.reserve(static_cast<std::size_t>(size));
  char block[1 << 16];
  while (in) {
    in.read(block, sizeof block);
    text.append(block, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes) {
      throw Error(path.string(),
                  "is more than the " + std::to_string(max_bytes) + " bytes this reader accepts");
    }
  }
  if (in.bad()) throw Error(path.string(), "cannot read");
  return text;
}

fs::path temporary_path(const fs::path& target) {
  const auto [prefix, suffix] = temporary_parts(target);
  return target.parent_path() / (prefix + std::to_string(::getpid()) + suffix);
}

bool is_temporary_name(std::string_view file_name) { return temporary_pid(file_name) >= 0; }

bool is_temporary_of(const fs::path& target, std::string_view file_name) {
  const auto [prefix, suffix] = temporary_parts(target);
  if (!file_name.starts_with(prefix) || !file_name.ends_with(suffix)) return false;
  const std::string_view pid =
      file_name.substr(prefix.size(), file_name.size() - prefix.size() - suffix.size());
  return is_pid_text(pid);
}

FileLock own_temporary(const fs::path& tmp, const fs::path& target) {
  try {
    return FileLock::acquire(lock_path(tmp), std::string(kLockText) + ", " + this_process_text());
  } catch (const Error& e) {
    if (target.empty()) throw;
    throw Error(target.string(), std::string("cannot write: ") + e.what());
  }
}

bool remove_if_abandoned(const fs::path& tmp) {
  const std::optional<FileLock> lock = FileLock::take_abandoned(lock_path(tmp), kLockText);
  if (!lock) return false;
  std::error_code ec;
  return fs::remove_all(tmp, ec) > 0;  // then the lock file, as the lock is released
}

void commit_temporary(const fs::path& tmp, const fs::path& target) {
  auto fail = [&](const std::string& what) {
    const std::string text = what + ": " + errno_text();
    remove_quietly(tmp);
    throw Error(target.string(), text);
  };
  if (!fsync_path(tmp, false)) fail("cannot fsync the temporary file");
  stop_here_if_asked(target);
  if (::rename(tmp.c_str(), target.c_str()) != 0) fail("cannot rename the temporary file");
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fsync_path(folder, true))
    throw Error(target.string(), "cannot fsync its folder: " + errno_text());
}

void write_via_temporary(const fs::path& target,
                         const std::function<void(const fs::path& tmp)>& write) {
  const fs::path tmp = temporary_path(target);
  const FileLock owner = own_temporary(tmp, target);
  try {
    write(tmp);
  } catch (...) {
    remove_quietly(tmp);
    throw;
  }
  commit_temporary(tmp, target);
}

void write_file_atomically(const fs::path& target, std::string_view bytes) {
  const fs::path tmp = temporary_path(target);
  const FileLock owner = own_temporary(tmp, target);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(target.string(), "cannot create " + tmp.string() + ": " + errno_text());
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string text = n == 0 ? "no space left" : errno_text();
      ::close(fd);
      remove_quietly(tmp);
      throw Error(target.string(), "cannot write: " + text);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) {
    const std::string text = errno_text();
    remove_quietly(tmp);
    throw Error(target.string(), "cannot write: " + text);
  }
  commit_temporary(tmp, target);
}

void write_file_atomically(const fs::path& target, std::span<const std::uint8_t> bytes) {
  write_file_atomically(
      target, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

void copy_file_atomically(const fs::path& source, const fs::path& target) {
  write_via_temporary(target, [&](const fs::path& tmp) {
    std::error_code ec;
    fs::copy_file(source, tmp, fs::copy_options::overwrite_existing, ec);
    if (ec) throw Error(source.string(), "cannot copy to " + target.string() + ": " + ec.message());
  });
}

bool process_is_running(long pid) {
  if (pid <= 0) return false;
  if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno != EPERM) return false;
  // /proc/PID/stat: "PID (COMMAND) STATE ..."; COMMAND may hold spaces and parentheses.
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(stat, text)) return true;  // no /proc: trust kill()
  const std::size_t close = text.rfind(')');
  return close == std::string::npos || close + 2 >= text.size() || text[close + 2] != 'Z';
}

int remove_stale_temporaries(const fs::path& folder, bool recursive) {
  int removed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code kind;
    const std::string name = it->path().filename().string();
    if (!is_temporary_name(name)) {
      if (recursive && it->is_directory(kind) && !it->is_symlink(kind))
        removed += remove_stale_temporaries(it->path(), true);
      continue;
    }
    if (name.ends_with(kLockSuffix)) {
      // A lock file whose temporary was renamed or removed just before its writer was killed.
      const fs::path tmp =
          it->path().parent_path() / name.substr(0, name.size() - kLockSuffix.size());
      if (!fs::exists(fs::symlink_status(tmp, kind))) remove_if_abandoned(tmp);
      continue;
    }
    if (remove_if_abandoned(it->path())) ++removed;
  }
  return removed;
}

}  // namespace alvinn
