#include "datasets/manifest.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>

#include "common/error.h"
#include "common/hash.h"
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

Manifest read_manifest(const fs::path& dir) {
  const fs::path path = dir / kManifestName;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(dir.string(), "no such dataset folder");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string(), "missing manifest (not a dataset folder?)");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw Error(path.string(), std::string("malformed JSON: ") + e.what());
  }
  Manifest m;
  try {
    if (!j.is_object() || j.value("format", "") != kManifestFormat)
      throw Error(path.string(), "not an alvinn dataset manifest");
    const int version = j.at("format_version").get<int>();
    if (version != kManifestVersion)
      throw Error(path.string(), "manifest format version " + std::to_string(version) +
                                     ", this program reads version " +
                                     std::to_string(kManifestVersion));
    for (const auto& e : j.at("episodes")) {
      ManifestEntry entry;
      entry.file = e.at("file").get<std::string>();
      entry.steps = e.at("steps").get<size_t>();
      entry.scenario = e.at("scenario").get<std::string>();
      entry.seed = e.at("seed").get<uint64_t>();
      entry.dagger_iteration = e.at("dagger_iteration").get<int32_t>();
      entry.beta = e.at("beta").get<double>();
      entry.bytes = e.at("bytes").get<uint64_t>();
      entry.fnv1a64 = e.at("fnv1a64").get<std::string>();
      if (entry.file.empty() || entry.file.find('/') != std::string::npos)
        throw Error(path.string(), "episode file name '" + entry.file + "' is not a plain name");
      m.episodes.push_back(std::move(entry));
    }
  } catch (const json::exception& e) {
    throw Error(path.string(),
                std::string("manifest lacks a field or has a wrong type: ") + e.what());
  }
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
                        {"fnv1a64", e.fnv1a64}});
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
  if (fs::exists(dir_ / kManifestName))
    manifest_ = read_manifest(dir_);
  else
    write_manifest(dir_, manifest_);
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
  if (name.find('/') != std::string::npos || is_temporary_name(name))
    throw Error((dir_ / name).string(), "episode file name must be a plain name");
  write_episode_file(dir_ / name, episode);
  return count(name);
}

ManifestEntry DatasetWriter::adopt(const std::string& file) {
  if (file.find('/') != std::string::npos || is_temporary_name(file))
    throw Error((dir_ / file).string(), "episode file name must be a plain name");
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
