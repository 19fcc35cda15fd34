#include "datasets/manifest.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <system_error>
#include <thread>
#include <utility>

#include "common/error.h"
#include "common/hash.h"
#include "common/names.h"
#include "common/problems.h"
#include "common/text_file.h"
#include "datasets/episode_file.h"

namespace alvinn::datasets {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr int kManifestVersion = 1;
constexpr const char* kManifestFormat = "alvinn-dataset";

// Index NNNNNN of "episode_NNNNNN.h5", or -1 for any other name.
long episode_index(const std::string& name) {
  const std::string prefix = "episode_", suffix = ".h5";
  if (name.size() <= prefix.size() + suffix.size() || name.rfind(prefix, 0) != 0 ||
      name.substr(name.size() - suffix.size()) != suffix)
    return -1;
  const std::string digits =
      name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 12) return -1;
  return std::stol(digits);
}
}  // namespace

size_t Manifest::total_steps() const {
  size_t n = 0;
  for (const auto& e : episodes) n += e.steps;
  return n;
}

long Manifest::find(const std::string& file) const {
  for (size_t i = 0; i < episodes.size(); ++i)
    if (episodes[i].file == file) return long(i);
  return -1;
}

namespace {

// Reads the fields of one entry, adding a problem for each one missing or unfit (`where`
// is "episodes[3]").
class EntryReader {
 public:
  EntryReader(const json& e, std::string where, Problems& p)
      : e_(e), where_(std::move(where)), p_(p) {}

  const json* field(const char* key) {
    if (!e_.is_object() || !e_.contains(key)) {
      p_.add(where_ + ": missing '" + key + "'");
      return nullptr;
    }
    return &e_.at(key);
  }
  std::string text(const char* key) {
    const json* v = field(key);
    if (v && !v->is_string()) p_.add(where_ + "." + key + ": expected a string");
    return v && v->is_string() ? v->get<std::string>() : std::string();
  }
  // A whole number in [0, max]; JSON's negative numbers and fractions are refused (a plain
  // get<size_t>() would wrap -5 into 18446744073709551611).
  uint64_t count(const char* key, uint64_t max) {
    const json* v = field(key);
    if (!v) return 0;
    if (!v->is_number_unsigned() || v->get<uint64_t>() > max) {
      p_.add(where_ + "." + key + ": " + v->dump() + " is not a whole number in 0.." +
             std::to_string(max));
      return 0;
    }
    return v->get<uint64_t>();
  }
  double fraction(const char* key) {
    const json* v = field(key);
    if (!v) return 0;
    const double d = v->is_number() ? v->get<double>() : -1;
    if (!(d >= 0 && d <= 1)) p_.add(where_ + "." + key + ": " + v->dump() + " is not in [0, 1]");
    return d >= 0 && d <= 1 ? d : 0;
  }

 private:
  const json& e_;
  std::string where_;
  Problems& p_;
};

bool is_hash_text(const std::string& h) {
  return h.size() == 16 && h.find_first_not_of("0123456789abcdef") == std::string::npos;
}

// Most steps an entry may count: 10^9 (a 30x32 episode of that length is ~1 TB).
constexpr uint64_t kMaxSteps = 1000000000;
}  // namespace

Manifest read_manifest(const fs::path& dir) {
  const fs::path path = dir / kManifestName;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(dir.string(), "no such dataset folder");
  if (!fs::exists(path, ec)) throw Error(path.string(), "missing manifest (not a dataset folder?)");
  json j;
  try {
    j = json::parse(read_text_file(path, kMaxManifestBytes));
  } catch (const json::exception& e) {
    throw Error(path.string(), std::string("malformed JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != kManifestFormat)
    throw Error(path.string(), "not an alvinn dataset manifest");
  if (!j.contains("format_version") || j["format_version"] != kManifestVersion)
    throw Error(
        path.string(),
        "manifest format version " +
            (j.contains("format_version") ? j["format_version"].dump() : std::string("missing")) +
            ", this program reads version " + std::to_string(kManifestVersion));
  if (!j.contains("episodes") || !j["episodes"].is_array())
    throw Error(path.string(), "'episodes' must be an array");
  Manifest m;
  Problems p;
  std::map<std::string, int> listed;
  const json& episodes = j["episodes"];
  for (size_t i = 0; i < episodes.size(); ++i) {
    EntryReader r(episodes[i], "episodes[" + std::to_string(i) + "]", p);
    ManifestEntry entry;
    entry.file = r.text("file");
    entry.steps = size_t(r.count("steps", kMaxSteps));
    entry.scenario = r.text("scenario");
    entry.seed = r.count("seed", UINT64_MAX);
    entry.dagger_iteration = int32_t(r.count("dagger_iteration", INT32_MAX));
    entry.beta = r.fraction("beta");
    entry.bytes = r.count("bytes", UINT64_MAX);
    entry.fnv1a64 = r.text("fnv1a64");
    if (episodes[i].is_object() && episodes[i].contains("plan")) entry.plan = r.text("plan");
    const std::string where = "episodes[" + std::to_string(i) + "]";
    p.need(is_plain_name(entry.file), where + ": " + plain_name_message(entry.file, "file"));
    p.need(is_hash_text(entry.fnv1a64), where + ".fnv1a64: expected 16 lower-case hex digits");
    if (++listed[entry.file] == 2)
      p.add("episode file '" + entry.file + "' is listed more than once");
    if (p.list().size() > 20) break;  // enough to say what is wrong
    m.episodes.push_back(std::move(entry));
  }
  p.throw_if_any(path.string());
  return m;
}

void write_manifest(const fs::path& dir, const Manifest& m) {
  json episodes = json::array();
  for (const auto& e : m.episodes)
    episodes.push_back({{"file", e.file},
                        {"steps", e.steps},
                        {"scenario", e.scenario},
                        {"seed", e.seed},
                        {"dagger_iteration", e.dagger_iteration},
                        {"beta", e.beta},
                        {"bytes", e.bytes},
                        {"fnv1a64", e.fnv1a64},
                        {"plan", e.plan}});
  const json j = {
      {"format", kManifestFormat}, {"format_version", kManifestVersion}, {"episodes", episodes}};
  write_file_atomically(dir / kManifestName, j.dump(1) + "\n");
}

std::string file_hash_text(const fs::path& file) { return hex64(file_fnv1a64(file)); }

std::vector<std::string> scan_episode_files(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (is_temporary_name(name) || it->path().extension() != ".h5") continue;
    names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string entry_file_problem(const fs::path& file, const ManifestEntry& entry) {
  std::error_code ec;
  const auto size = fs::file_size(file, ec);
  if (ec) return "listed in the manifest but missing (" + ec.message() + ")";
  if (size != entry.bytes)
    return "is " + std::to_string(size) + " bytes, the manifest counted " +
           std::to_string(entry.bytes) + " bytes: it is not the file the manifest counted";
  if (file_hash_text(file) != entry.fnv1a64)
    return "contents differ from the manifest's hash " + entry.fnv1a64 +
           ": it is not the file the manifest counted";
  return "";
}

Episode read_counted_episode(const fs::path& dir, const ManifestEntry& entry) {
  const fs::path file = dir / entry.file;
  const std::string wrong = entry_file_problem(file, entry);
  if (!wrong.empty()) throw Error(file.string(), wrong);
  return read_episode_file(file);
}

Episode read_episode_file_checked(const fs::path& file) {
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  std::error_code ec;
  if (fs::is_regular_file(dir / kManifestName, ec)) {
    for (const ManifestEntry& e : read_manifest(dir).episodes) {
      if (e.file == file.filename().string()) return read_counted_episode(dir, e);
    }
  }
  return read_episode_file(file);
}

std::vector<std::string> verify_dataset(const fs::path& dir, bool hashes) {
  std::vector<std::string> problems;
  const Manifest m = read_manifest(dir);
  for (const auto& e : m.episodes) {
    const fs::path p = dir / e.file;
    std::error_code ec;
    const auto size = fs::file_size(p, ec);
    if (ec) {
      problems.push_back(p.string() + ": listed in the manifest but missing");
      continue;
    }
    if (size != e.bytes) {
      problems.push_back(p.string() + ": size " + std::to_string(size) + " bytes, manifest says " +
                         std::to_string(e.bytes));
      continue;
    }
    if (hashes && file_hash_text(p) != e.fnv1a64)
      problems.push_back(p.string() + ": contents differ from the manifest's hash");
  }
  return problems;
}

DatasetWriter::DatasetWriter(fs::path dir) : dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (!fs::is_directory(dir_))
    throw Error(dir_.string(), "cannot create the dataset folder: " + ec.message());
  std::string held_by;
  const std::string me = "alvinn dataset writer, " + this_process_text();
  auto lock = FileLock::try_acquire(dir_ / kWriterLockName, me, &held_by);
  // A writer of this host that is gone, whose lock is still held: its last children (a
  // killed command's workers) are on their way out. Wait for them, a few seconds at most.
  for (int i = 0; !lock && i < 100 && holder_is_gone(held_by); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (auto again = FileLock::try_acquire(dir_ / kWriterLockName, me, &held_by))
      lock.emplace(std::move(*again));
  }
  if (!lock) {
    throw Error(dir_.string(), "another process is writing this dataset (" +
                                   (held_by.empty() ? std::string("unknown") : held_by) +
                                   "): one writer per dataset folder; wait for it to end or "
                                   "choose another folder");
  }
  lock_.emplace(std::move(*lock));
  if (fs::exists(dir_ / kManifestName)) {
    manifest_ = read_manifest(dir_);
  } else {
    // A new dataset only in a new or empty folder: never one that holds other files.
    for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (is_temporary_name(name) || name == kWriterLockName) continue;
      throw Error(dir_.string(), "holds files (" + name + ") but no " + kManifestName +
                                     ": it is not a dataset folder; choose a new or empty one");
    }
    write_manifest(dir_, manifest_);
  }
  remove_stale_temporaries(dir_);
  // Never reuse a name that exists on disk, counted or not.
  for (const auto& e : manifest_.episodes)
    next_index_ = std::max(next_index_, episode_index(e.file) + 1);
  for (const auto& name : scan_episode_files(dir_))
    next_index_ = std::max(next_index_, episode_index(name) + 1);
}

std::string DatasetWriter::next_name() const {
  char name[32];
  std::snprintf(name, sizeof name, "episode_%06ld.h5", next_index_);
  return name;
}

ManifestEntry DatasetWriter::add(const Episode& episode, const std::string& file) {
  const std::string name = file.empty() ? next_name() : file;
  check_plain_name(name, "episode file", dir_.string());
  if (is_temporary_name(name))
    throw Error((dir_ / name).string(), "an episode file may not have a temporary's name");
  write_episode_file(dir_ / name, episode);
  return count(name);
}

ManifestEntry DatasetWriter::adopt(const std::string& file) {
  check_plain_name(file, "episode file", dir_.string());
  if (is_temporary_name(file))
    throw Error((dir_ / file).string(), "an episode file may not have a temporary's name");
  return count(file);
}

ManifestEntry DatasetWriter::count(const std::string& name) {
  const fs::path path = dir_ / name;
  const EpisodeHeader h = read_episode_header(path);
  ManifestEntry entry;
  entry.file = name;
  entry.steps = h.steps;
  entry.scenario = h.scenario;
  entry.seed = h.seed;
  entry.dagger_iteration = h.dagger_iteration;
  entry.beta = h.beta;
  entry.plan = h.plan;
  entry.bytes = fs::file_size(path);
  entry.fnv1a64 = file_hash_text(path);
  Manifest updated = manifest_;
  const long at = updated.find(name);
  if (at >= 0)
    updated.episodes[size_t(at)] = entry;
  else
    updated.episodes.push_back(entry);
  write_manifest(dir_, updated);
  manifest_ = std::move(updated);
  next_index_ = std::max(next_index_, episode_index(name) + 1);
  return entry;
}

}  // namespace alvinn::datasets
