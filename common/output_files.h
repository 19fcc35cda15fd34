#pragma once
// Outputs that never clobber what is not theirs. Every command claims its outputs before any
// work, so that a bad output path fails in a second, not after an hour of driving:
// - a file: its folder exists (or is made) and is writable, and a file already there is of
//   the kind the command writes (a model file for `train --out`, a results file for
//   `bench --out`, ...: recognised by its magic or format, never by its name) — then the
//   command says that it replaces it; anything else is refused;
// - a run folder: absent, empty, or a run of the same kind (its marker file recognised and
//   every entry one such a run writes) — the last only when the user asked for the old run
//   to be replaced whole (--force); a folder holding anything else is refused, flag or not.
// A folder a run fills in one go (drive's) is written as a StagedFolder: beside the target
// under the temporary naming of common/text_file.h and swapped in at the end, so a reader
// sees the old run or the new one, never a mix, and a failed run leaves the old one as it was.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "common/file_lock.h"

namespace alvinn {

// The first `n` bytes of a file ("" when it cannot be read).
std::string file_head(const std::filesystem::path& file, std::size_t n = 4096);

// A kind of file a command writes.
struct FileKind {
  const char* name;                                  // "model file", "PNG image"
  bool (*recognises)(const std::filesystem::path&);  // true for a file of this kind
};

// Image and video files, recognised by their magic: a PNG; an MP4/MOV (an ISO media "ftyp"
// box) or a Matroska file (EBML). The outputs of `render`, `video` and `drive --video`.
extern const FileKind kPngFileKind;
extern const FileKind kVideoFileKind;

// Creates `dir` (and its parents) unless it exists. Throws alvinn::Error(dir, problem) when
// it cannot be made or is not a writable folder.
void make_writable_folder(const std::filesystem::path& dir);

// Claims `file` for writing before any work: make_writable_folder(its folder), and `file`
// absent or a regular file of `kind`. Returns true when a file of its kind is there (it will
// be replaced; the caller says so). Throws alvinn::Error(file, problem) otherwise.
bool claim_output_file(const std::filesystem::path& file, const FileKind& kind);

// A kind of run folder.
struct FolderKind {
  const char* name;    // "alvinn drive run"
  const char* marker;  // the file every such run holds, e.g. "stats.json"
  bool (*recognises_marker)(const std::filesystem::path& marker);
  bool (*owns)(std::string_view entry_name);  // true for names such a run writes
};

// What a claimed run folder held.
enum class FolderState { kAbsent, kEmpty, kOwnRun };

// Claims `dir` for a new run of `kind` before any work (see the header comment); `flag` is
// the option that allows replacing an old run ("--force"), named in the refusal. The parent
// of an absent folder is made and must be writable. Throws alvinn::Error(dir, problem).
FolderState claim_output_folder(const std::filesystem::path& dir, const FolderKind& kind,
                                bool replace, const std::string& flag);

// A run's output folder built beside its target and put in place whole by commit().
class StagedFolder {
 public:
  // Claims `target` (claim_output_folder; a trailing '/' or '.' names the folder itself),
  // removes staging folders of its earlier runs whose owner is gone (remove_if_abandoned),
  // and makes this run's, temporary_path(target) (TARGET.tmp-PID, out.v2 -> out.tmp-PID.v2),
  // owned (own_temporary) for this object's life. Throws alvinn::Error.
  StagedFolder(std::filesystem::path target, const FolderKind& kind, bool replace,
               const std::string& flag);
  // Removes the staging folder unless committed.
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;
  // Where the run writes its files.
  const std::filesystem::path& path() const { return staging_; }
  // True when commit() replaces an earlier run.
  bool replaces() const { return replaces_; }
  // Puts the staging folder in place of the target: claims the target again first (whatever
  // appeared there during the run is never replaced unless it is a run of this kind and
  // replacing was allowed), then renames into an absent or empty target without replacing
  // anything, or exchanges atomically with the old run, which is then removed. On failure the
  // new run stays at path() (the error says so) and the target as it was. Throws
  // alvinn::Error(target, problem).
  void commit();

 private:
  std::filesystem::path target_, staging_;
  const FolderKind* kind_;
  std::string flag_;
  bool replace_ = false;
  bool replaces_ = false;
  bool committed_ = false;
  bool keep_staging_ = false;      // a failed commit leaves the new run where it is
  std::optional<FileLock> owner_;  // the staging folder's lock (released last)
};

}  // namespace alvinn
