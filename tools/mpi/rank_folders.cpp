#include "tools/mpi/rank_folders.h"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "common/error.h"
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

}  // namespace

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
          append_field(snap, read_text_file(e.path(), ~std::uintmax_t{0}));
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
  if (ranks->rank() == 0) return;
  std::string_view in = got;
  if (take_field(in) == "0") return;
  fs::create_directories(local);
  while (!in.empty()) {
    const fs::path rel(std::string(take_field(in)));
    const std::string_view bytes = take_field(in);
    const fs::path target = fs::path(local) / rel;
    fs::create_directories(target.parent_path());
    write_file_atomically(target, bytes);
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
  char b[512];
  std::snprintf(b, sizeof b,
                "MPI: %d ranks; rank 0 sent + received %llu bytes of episodes and results, "
                "%llu bytes of gradients (%llu steps), %llu bytes of folder copies\n",
                process_rank_count(), static_cast<unsigned long long>(t.episode_bytes),
                static_cast<unsigned long long>(t.gradient_bytes),
                static_cast<unsigned long long>(t.gradient_steps),
                static_cast<unsigned long long>(t.sync_bytes));
  return b;
}

}  // namespace alvinn::tools
