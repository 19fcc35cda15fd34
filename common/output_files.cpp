#include "common/output_files.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <system_error>

#include "common/error.h"
#include "common/text_file.h"

namespace fs = std::filesystem;

namespace alvinn {
namespace {

std::string errno_text() { return std::strerror(errno); }

// One entry of a folder, for messages ("summary.json" or "data/").
std::string entry_text(const fs::directory_entry& e) {
  std::error_code ec;
  return e.path().filename().string() + (e.is_directory(ec) ? "/" : "");
}

}  // namespace

const FileKind kPngFileKind = {
    "PNG image", [](const fs::path& p) { return file_head(p, 8) == "\x89PNG\r\n\x1a\n"; }};

const FileKind kVideoFileKind = {"video file", [](const fs::path& p) {
                                   const std::string h = file_head(p, 12);
                                   return (h.size() == 12 && h.substr(4, 4) == "ftyp") ||
                                          h.starts_with("\x1a\x45\xdf\xa3");
                                 }};

std::string file_head(const fs::path& file, std::size_t n) {
  std::ifstream in(file, std::ios::binary);
  std::string head(n, '\0');
  in.read(head.data(), static_cast<std::streamsize>(n));
  head.resize(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  return head;
}

void make_writable_folder(const fs::path& dir) {
  const fs::path d = dir.empty() ? fs::path(".") : dir;
  std::error_code ec;
  fs::create_directories(d, ec);
  if (!fs::is_directory(d, ec))
    throw Error(d.string(),
                "cannot create the folder" + (ec ? ": " + ec.message() : std::string()));
  if (::access(d.c_str(), W_OK | X_OK) != 0)
    throw Error(d.string(), "the folder is not writable: " + errno_text());
}

bool claim_output_file(const fs::path& file, const FileKind& kind) {
  try {
    make_writable_folder(file.parent_path());
  } catch (const Error& e) {
    // Named by the user's file first, then the folder that is the problem.
    throw Error(file.string(), std::string("cannot be written: ") + e.what());
  }
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(file, ec);
  if (!fs::exists(st)) return false;
  if (fs::is_directory(st))
    throw Error(file.string(), std::string("is a folder, not a ") + kind.name);
  if (!fs::is_regular_file(st) || !kind.recognises(file)) {
    throw Error(file.string(), std::string("exists and is not a ") + kind.name +
                                   ": refusing to replace it (move it away or choose another "
                                   "name)");
  }
  return true;
}

FolderState claim_output_folder(const fs::path& dir, const FolderKind& kind, bool replace,
                                const std::string& flag) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(dir, ec);
  if (!fs::exists(st)) {
    make_writable_folder(dir.has_parent_path() ? dir.parent_path() : fs::path("."));
    return FolderState::kAbsent;
  }
  if (!fs::is_directory(st)) throw Error(dir.string(), "exists and is not a folder");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw Error(dir.string(), "the folder is not writable: " + errno_text());
  bool marked = false, marker_seen = false;
  std::string first, foreign;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (first.empty()) first = entry_text(*it);
    if (name == kind.marker) {
      marker_seen = true;
      marked = it->is_regular_file(ec) && kind.recognises_marker(it->path());
    }
    if (!kind.owns(name) && !is_temporary_name(name) && foreign.empty()) foreign = entry_text(*it);
  }
  if (ec) throw Error(dir.string(), "cannot list the folder: " + ec.message());
  if (first.empty()) return FolderState::kEmpty;
  if (!marked || !foreign.empty()) {
    throw Error(dir.string(),
                "is not empty and is not " + std::string(kind.name) + " (it holds " +
                    (!foreign.empty() ? foreign
                     : marker_seen ? "a " + std::string(kind.marker) + " that is not such a run's"
                                   : first + " but no " + kind.marker) +
                    "): choose a new or empty folder");
  }
  if (!replace) {
    throw Error(dir.string(), "holds an earlier " + std::string(kind.name) + "; give " + flag +
                                  " to replace it whole, or choose another folder");
  }
  return FolderState::kOwnRun;
}

namespace {

// `runs/x/`, `runs/x/.` and `.` name a folder whose staging folder must sit beside it, not in
// it: the folder's own name, made absolute where the text has none.
fs::path folder_itself(const fs::path& target) {
  fs::path t = target.lexically_normal();
  if (!t.has_filename() || t.filename() == "." || t.filename() == "..")
    t = fs::absolute(t).lexically_normal();
  while (!t.empty() && !t.has_filename() && t != t.root_path()) t = t.parent_path();
  return t;
}

}  // namespace

StagedFolder::StagedFolder(fs::path target, const FolderKind& kind, bool replace,
                           const std::string& flag)
    : target_(folder_itself(target)), kind_(&kind), flag_(flag), replace_(replace) {
  replaces_ = claim_output_folder(target_, kind, replace, flag) == FolderState::kOwnRun;
  // Staging folders of earlier runs of this target whose owner is gone (kill -9), by the one
  // naming rule and the one ownership test of common/text_file.h; their lock files too.
  const fs::path parent = target_.has_parent_path() ? target_.parent_path() : fs::path(".");
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    std::string name = it->path().filename().string();
    if (name.ends_with(".lock")) name.resize(name.size() - 5);
    if (is_temporary_of(target_, name)) remove_if_abandoned(parent / name);
  }
  staging_ = temporary_path(target_);
  owner_.emplace(own_temporary(staging_));
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec))
    throw Error(target_.string(), "cannot create the staging folder " + staging_.string() +
                                      (ec ? ": " + ec.message() : std::string()));
}

StagedFolder::~StagedFolder() {
  // A kept run loses its lock file with the lock, so no clean-up ever takes it for a leftover.
  if (committed_ || keep_staging_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagedFolder::commit() {
  ALVINN_CHECK(!committed_);
  const auto fail = [&](const std::string& problem) {
    keep_staging_ = true;
    throw Error(target_.string(), problem + "; the new run is kept in " + staging_.string());
  };
  // Claimed again: the run may have taken an hour, and the folder is the user's meanwhile.
  FolderState state = FolderState::kAbsent;
  try {
    state = claim_output_folder(target_, *kind_, replace_, flag_);
  } catch (const Error& e) {
    fail(std::string("changed during the run: ") + e.what());
  }
  std::error_code ec;
  if (state == FolderState::kEmpty && ::rmdir(target_.c_str()) != 0)
    fail("cannot put the new run in place: " + errno_text());  // no longer empty
  if (state != FolderState::kOwnRun) {
    // Into an absent target, never over something that appeared there this instant.
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_NOREPLACE) != 0) {
      if ((errno != EINVAL && errno != ENOSYS) || fs::exists(fs::symlink_status(target_, ec)) ||
          ::rename(staging_.c_str(), target_.c_str()) != 0)
        fail("cannot put the new run in place: " + errno_text());
    }
    committed_ = true;
    return;
  }
  // Swap the two folders in one step; the old run is then at the staging name.
  if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0) {
    committed_ = true;
    fs::remove_all(staging_, ec);  // the old run
    return;
  }
  if (errno != EINVAL && errno != ENOSYS) fail("cannot put the new run in place: " + errno_text());
  // A file system without the exchange: the old run aside, then the new one in (not one
  // step; a failure puts the old run back).
  const fs::path old = target_.parent_path() /
                       (target_.filename().string() + ".old" +
                        staging_.filename().string().substr(target_.filename().string().size()));
  if (::rename(target_.c_str(), old.c_str()) != 0)
    fail("cannot put the new run in place: " + errno_text());
  if (::rename(staging_.c_str(), target_.c_str()) != 0) {
    const std::string problem = errno_text();
    ::rename(old.c_str(), target_.c_str());
    fail("cannot put the new run in place: " + problem);
  }
  committed_ = true;
  fs::remove_all(old, ec);
}

}  // namespace alvinn
