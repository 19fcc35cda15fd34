#include "tools/mpi/rank_folders.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "common/error.h"
#include "common/hash.h"
#include "common/ranks.h"
#include "common/text_file.h"
#include "tools/scratch_dir.h"

namespace fs = std::filesystem;

namespace alvinn::tools {
namespace {

std::unique_ptr<ScratchDir>& replica_root() {
  static std::unique_ptr<ScratchDir> root;
  return root;
}

// A file's check on a shared file system: "SIZE:FNV1A64" of its bytes.
std::string check_of(std::string_view bytes) {
  return std::to_string(bytes.size()) + ":" + std::to_string(fnv1a64_text(bytes));
}

// rank 0's path for this rank's `local` output: under the replica root, the same path without
// the root; anything else is the same path on every rank.
std::string shared_path_of(const std::string& local) {
  const auto& root = replica_root();
  if (process_rank() == 0 || !root) return local;
  const fs::path l = fs::path(local).lexically_normal();
  const fs::path rel = l.lexically_relative(root->path());
  if (rel.empty() || *rel.begin() == "..") return local;
  return (fs::path("/") / rel).string();
}

}  // namespace

bool shared_filesystem_from_env() {
  const char* v = std::getenv("ALVINN_SHARED_FS");
  if (v == nullptr || *v == '\0' || std::string(v) == "0") return false;
  if (std::string(v) == "1") return true;
  throw Error("ALVINN_SHARED_FS", std::string("expected 1 (the ranks share the file system of "
                                              "the outputs) or 0, got '") +
                                      v + "'");
}

void setup_shared_filesystem() {
  Ranks* ranks = process_ranks();
  if (ranks == nullptr) return;
  std::string mine(1, '0');
  try {
    if (shared_filesystem_from_env()) mine[0] = '1';
  } catch (const Error& e) {
    mine = std::string(e.what());
  }
  // Every rank sees every rank's setting: all stop alike when they disagree.
  const std::vector<std::string> all = ranks->all_gather(mine);
  for (int r = 0; r < ranks->size(); ++r) {
    const std::string& v = all[static_cast<std::size_t>(r)];
    if (v != "0" && v != "1") {
      ranks_agreed_to_stop() = true;
      throw Error("rank " + std::to_string(r) + ": " + v);
    }
    if (v != all[0]) {
      ranks_agreed_to_stop() = true;
      throw Error("ALVINN_SHARED_FS", "rank 0 has it " + std::string(all[0] == "1" ? "" : "un") +
                                          "set, rank " + std::to_string(r) +
                                          " not: give it to every rank (mpirun -x "
                                          "ALVINN_SHARED_FS=1)");
    }
  }
  if (all[0] == "1") set_shared_output_path(shared_path_of);
}

std::string without_replica_root(const std::string& text) {
  const auto& root = replica_root();
  if (!root || root->path().empty()) return text;
  std::string out = text;
  for (std::size_t at = out.find(root->path()); at != std::string::npos;
       at = out.find(root->path(), at)) {
    out.erase(at, root->path().size());
  }
  return out;
}

std::string rank_local_path(const std::string& path) {
  if (process_rank() == 0) return path;
  auto& root = replica_root();
  if (!root) root = std::make_unique<ScratchDir>("rank" + std::to_string(process_rank()));
  const fs::path abs = fs::absolute(path).lexically_normal();
  return (fs::path(root->path()) / abs.relative_path()).string();
}

void sync_folder_from_rank0(const std::string& folder, const std::string& local) {
  Ranks* ranks = process_ranks();
  if (ranks == nullptr) return;
  // Rank 0's snapshot: "1" (the folder exists) or "0", then (relative path, bytes) per file.
  const bool shared = static_cast<bool>(shared_output_path());
  std::string snap;
  std::string problem;
  if (ranks->rank() == 0) {
    try {
      std::error_code ec;
      if (!fs::is_directory(folder, ec)) {
        append_field(snap, "0");
      } else {
        append_field(snap, "1");
        for (const auto& e : fs::recursive_directory_iterator(folder)) {
          if (!e.is_regular_file() || e.path().extension() == ".lock") continue;
          append_field(snap, fs::relative(e.path(), folder).generic_string());
          const std::string bytes = read_text_file(e.path(), ~std::uintmax_t{0});
          // On a shared file system the others read the file there: only its check crosses.
          append_field(snap, shared ? check_of(bytes) : bytes);
        }
      }
    } catch (const std::exception& e) {
      problem = e.what();
    }
    // The others wait in the broadcast: they learn of a failure through it.
    if (!problem.empty()) snap.clear();
  }
  const std::string got = ranks->broadcast(snap);
  rank_traffic().sync_bytes += got.size() * (ranks->rank() == 0 ? ranks->size() - 1 : 1);
  if (got.empty()) {
    ranks_agreed_to_stop() = true;
    throw Error(folder,
                "rank 0 (host of the run) could not read it to copy it to the other "
                "ranks" +
                    (problem.empty() ? std::string() : ": " + problem));
  }
  std::string_view in = got;
  std::string missing;  // shared file system: a file this rank does not find whole
  if (ranks->rank() != 0 && take_field(in) == "1") {
    fs::create_directories(local);
    while (!in.empty()) {
      const fs::path rel(std::string(take_field(in)));
      const std::string_view field = take_field(in);
      const fs::path target = fs::path(local) / rel;
      fs::create_directories(target.parent_path());
      if (!shared) {
        write_file_atomically(target, field);
        continue;
      }
      const fs::path there = fs::path(folder) / rel;
      std::string bytes;
      std::error_code ec;
      if (fs::is_regular_file(there, ec)) bytes = read_text_file(there, ~std::uintmax_t{0});
      if (check_of(bytes) != field) {
        if (missing.empty()) {
          missing = there.string() + ": rank " + std::to_string(ranks->rank()) + " (host " +
                    ranks->host() + ") does not find rank 0's file " +
                    (fs::exists(there, ec) ? "whole" : "at all") +
                    " on the shared file system (ALVINN_SHARED_FS=1): do all ranks see one file "
                    "system at this path? Run without ALVINN_SHARED_FS to copy over MPI";
        }
        continue;
      }
      rank_traffic().shared_fs_bytes += bytes.size();
      write_file_atomically(target, bytes);
    }
  }
  if (!shared) return;
  for (const std::string& m : ranks->all_gather(missing)) {
    if (!m.empty()) {
      ranks_agreed_to_stop() = true;
      throw Error(m);
    }
  }
}

void check_command_runs_across_ranks(const std::string& name) {
  if (process_rank_count() == 1 || name.empty()) return;  // "" = --help, --version
  if (name == "dagger" || name == "collect" || name == "bench") return;
  throw Error("alvinn " + name,
              "does not run across MPI ranks (dagger, collect and bench do): run it without "
              "mpirun, or with -np 1");
}

std::string rank_traffic_summary() {
  if (process_rank_count() == 1) return "";
  const RankTraffic& t = rank_traffic();
  // Every rank's time in the exchanges (collective: every rank ends its command here).
  char mine[160];
  std::snprintf(mine, sizeof mine, "%.2f/%.2f/%.2f/%.2f, %llu episodes",
                static_cast<double>(t.exchange_ns.load()) * 1e-9,
                static_cast<double>(t.episode_exchange_ns.load()) * 1e-9,
                static_cast<double>(t.gradient_exchange_ns.load()) * 1e-9,
                static_cast<double>(t.validation_ns.load()) * 1e-9,
                static_cast<unsigned long long>(t.episodes_run.load()));
  std::string waits;
  if (Ranks* ranks = process_ranks()) {
    const std::vector<std::string> all = ranks->all_gather(mine);
    for (std::size_t r = 0; r < all.size(); ++r) {
      waits += (r ? "; " : "") + std::to_string(r) + ": " + all[r];
    }
  }
  const std::string shared =
      shared_output_path() ? "; shared file system: " + std::to_string(t.shared_fs_bytes.load()) +
                                 " bytes of files written or read there by rank 0"
                           : "";
  char b[2048];
  std::snprintf(b, sizeof b,
                "MPI: %d ranks; rank 0 sent + received %llu bytes of episodes and results, "
                "%llu bytes of gradients (%llu steps), %llu bytes of folder copies%s; "
                "per rank, seconds in exchanges (all/after episodes/training's gradients) and in "
                "training's validation, and episodes run: %s\n",
                process_rank_count(), static_cast<unsigned long long>(t.episode_bytes),
                static_cast<unsigned long long>(t.gradient_bytes),
                static_cast<unsigned long long>(t.gradient_steps),
                static_cast<unsigned long long>(t.sync_bytes), shared.c_str(), waits.c_str());
  return b;
}

}  // namespace alvinn::tools
