#pragma once
// A dataset is a folder of episode files plus "manifest.json" listing the episodes that
// count. An episode file lands first (atomically), then the manifest is replaced
// atomically with the new entry, so a writer killed at any moment leaves either nothing
// counted or a complete, listed episode. Files on disk but not in the manifest (and
// temporaries, common/text_file.h) do not count. One writer per folder at a time.
//
// manifest.json: {"format": "alvinn-dataset", "format_version": 1, "episodes": [
//   {"file": "episode_000000.h5", "steps": 600, "scenario": "...", "seed": 7,
//    "dagger_iteration": 0, "beta": 1.0, "bytes": 123456, "fnv1a64": "89ab...",
//    "plan": "..."}, ...]}
// "plan" (optional, "" when absent) is what the episode was recorded for
// (drive/episodes/rollout.h): a rerun adopts a leftover file only when its plan matches.
//
// Reading checks every entry — a plain file name (common/names.h) listed once, non-negative
// integer counts, beta in [0, 1], a 16-digit hex hash — and reports every problem at once;
// loading for training (training_data.h) checks each file's size, hash and steps against
// its entry before reading it.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/file_lock.h"
#include "datasets/episode.h"

namespace alvinn::datasets {

// File name of the manifest inside a dataset folder.
inline constexpr const char* kManifestName = "manifest.json";
// The lock file a DatasetWriter holds in its folder (common/file_lock.h).
inline constexpr const char* kWriterLockName = ".alvinn-writer.lock";

// One counted episode of a dataset folder.
struct ManifestEntry {
  std::string file;  // name inside the folder
  size_t steps = 0;
  std::string scenario;
  uint64_t seed = 0;
  int32_t dagger_iteration = 0;
  double beta = 1.0;
  uint64_t bytes = 0;   // file size [bytes]
  std::string fnv1a64;  // FNV-1a 64-bit hash of the file's bytes, 16 hex digits
  std::string plan;     // what it was recorded for ("" = not recorded; older datasets)
  bool operator==(const ManifestEntry&) const = default;
};

// Largest manifest read [bytes] (millions of entries); a larger file is refused unread.
inline constexpr std::uintmax_t kMaxManifestBytes = std::uintmax_t{64} << 20;

// The episodes of one dataset folder, in the order they were added.
struct Manifest {
  std::vector<ManifestEntry> episodes;

  // Total steps over all episodes.
  size_t total_steps() const;
  // Index of the entry for `file`, or -1.
  long find(const std::string& file) const;
};

// Reads DIR/manifest.json. Throws alvinn::Error(manifest path, problems) when the folder
// or manifest is missing, too large, the JSON is malformed or of another format version, or
// any entry is unfit (see the header comment).
Manifest read_manifest(const std::filesystem::path& dir);

// Replaces DIR/manifest.json atomically. Throws alvinn::Error on I/O failure.
void write_manifest(const std::filesystem::path& dir, const Manifest& manifest);

// The manifest's hash of a file: FNV-1a 64 of its bytes as 16 lower-case hex digits
// (common/hash.h). Throws alvinn::Error when the file cannot be read.
std::string file_hash_text(const std::filesystem::path& file);

// Episode files ("*.h5", not temporaries) present in DIR, sorted by name; counted or not.
std::vector<std::string> scan_episode_files(const std::filesystem::path& dir);

// Checks that every manifest entry's file exists with the recorded size (and, when
// `hashes` is set, hash). Returns the problems, empty when the dataset is intact.
std::vector<std::string> verify_dataset(const std::filesystem::path& dir, bool hashes);

// The problem of `file` against its manifest entry — size, then hash — or "" when it is
// the file the entry counted. Reads the whole file (for the hash).
std::string entry_file_problem(const std::filesystem::path& file, const ManifestEntry& entry);

// The episode `entry` of the dataset folder `dir` counted, read only after entry_file_problem
// found nothing: damaged bytes never reach libhdf5, whose parser has memory-safety defects on
// corrupt files (docs/RELIABILITY.md). Throws alvinn::Error naming the file otherwise.
Episode read_counted_episode(const std::filesystem::path& dir, const ManifestEntry& entry);

// The episode file at `file`, read as read_counted_episode does when its folder is a dataset
// whose manifest counts it (so `alvinn video` of a dataset's episode is checked too), and
// plainly otherwise. Throws alvinn::Error naming the file or the manifest.
Episode read_episode_file_checked(const std::filesystem::path& file);

// Appends episodes to one dataset folder (created if missing; an existing manifest is
// kept). Not thread-safe. One writer per folder across all processes (and hosts sharing it):
// the writer holds the flock of DIR/.alvinn-writer.lock for its life.
class DatasetWriter {
 public:
  // Opens or creates the folder and takes its writer lock. Throws alvinn::Error naming the
  // folder when it cannot be created, another writer holds it (the message says who: PID and
  // host), its manifest is unreadable, or it has no manifest but holds other files.
  explicit DatasetWriter(std::filesystem::path dir);

  // Writes `episode` as DIR/`file` (default: next "episode_NNNNNN.h5") atomically and then
  // counts it in the manifest. An entry of the same name is replaced (re-recording after
  // a crash duplicates nothing). Returns the entry. Throws alvinn::Error on failure; the
  // manifest is then unchanged.
  ManifestEntry add(const Episode& episode, const std::string& file = "");

  // Counts an episode file some other process already wrote into the folder (parallel
  // rollout workers): validates its header, hashes it, updates the manifest.
  ManifestEntry adopt(const std::string& file);

  // Name the next add() without a name would use.
  std::string next_name() const;
  const Manifest& manifest() const { return manifest_; }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  ManifestEntry count(const std::string& file);

  std::filesystem::path dir_;
  Manifest manifest_;
  long next_index_ = 0;
  std::optional<FileLock> lock_;
};

}  // namespace alvinn::datasets
