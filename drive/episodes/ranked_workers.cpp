#include "drive/episodes/ranked_workers.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "common/error.h"
#include "common/hash.h"
#include "common/ranks.h"
#include "common/text_file.h"

namespace alvinn::drive {
namespace {

// The episode index at which rank `rank` fails (the test hook), or -1.
int hook_failure_index(int rank) {
  const char* v = std::getenv("ALVINN_TEST_FAIL_RANK");
  if (v == nullptr || *v == '\0') return -1;
  int r = -1, k = -1;
  if (std::sscanf(v, "%d:%d", &r, &k) != 2 || r < 0 || k < 0) {
    throw Error("ALVINN_TEST_FAIL_RANK", std::string("expected RANK:EPISODE, got '") + v + "'");
  }
  return r == rank ? k : -1;
}

EpisodeFn with_test_hook(const EpisodeFn& fn, int rank) {
  const int fail_at = hook_failure_index(rank);
  if (fail_at < 0) return fn;
  return [fn, fail_at, rank](int index, std::uint64_t seed, int attempt) {
    if (index == fail_at) {
      throw Error("test hook ALVINN_TEST_FAIL_RANK",
                  "rank " + std::to_string(rank) + " fails at episode " + std::to_string(index));
    }
    return fn(index, seed, attempt);
  };
}

// Test hook of the shared file system: ALVINN_TEST_SHARED_FS_DROP=R makes rank R leave its
// episode files out of the shared folder (as a rank would on a file system that is not shared).
bool hook_drops_shared_files(int rank) {
  const char* v = std::getenv("ALVINN_TEST_SHARED_FS_DROP");
  return v != nullptr && *v != '\0' && std::atoi(v) == rank;
}

// What a receiving rank checks of a file on the shared file system: "SIZE:FNV1A64".
std::string file_check_of(std::string_view bytes) {
  return std::to_string(bytes.size()) + ":" + std::to_string(fnv1a64_text(bytes));
}

// One outcome and its files, as this rank sends it: the files' bytes, or, on a shared file
// system, only their size and checksum (the files themselves go to rank 0's folder, here).
void append_outcome(std::string& out, const EpisodeOutcome& o, const EpisodeFilesFn& files_of,
                    const SharedPathFn& shared, int rank) {
  nlohmann::json meta{{"index", o.index},
                      {"seed", o.seed},
                      {"ok", o.ok},
                      {"attempts", o.attempts},
                      {"failures", o.failures},
                      {"result", o.ok ? episode_result_to_json(o.result) : ""}};
  append_field(out, meta.dump());
  std::vector<std::filesystem::path> files;
  if (o.ok && files_of) files = files_of(o.index);
  append_field(out, std::to_string(files.size()));
  for (const auto& f : files) {
    const std::string bytes = read_text_file(f, ~std::uintmax_t{0});
    if (!shared) {
      append_field(out, bytes);
      continue;
    }
    const std::filesystem::path target = shared(f.string());
    if (target != f && !hook_drops_shared_files(rank)) {
      // Rank 0 made the folder before any episode ran; on a network file system this host
      // may not see it yet.
      std::filesystem::create_directories(target.parent_path());
      write_file_atomically(target, bytes);
      rank_traffic().shared_fs_bytes += bytes.size();
    }
    append_field(out, file_check_of(bytes));
  }
}

// On a shared file system: takes episode file `local` (this rank's path for it) from rank 0's
// folder, where rank `from` (host `host`) put it, checks it against what that rank sent, and
// copies it to `local` when that is another path (a replica). "" when all is well, else the
// problem.
std::string take_shared_file(const std::filesystem::path& local, std::string_view check,
                             const SharedPathFn& shared, int from, std::string_view host,
                             const Ranks& ranks) {
  const std::filesystem::path target = shared(local.string());
  const std::string who = "rank " + std::to_string(from) + " (host " + std::string(host) + ")";
  const std::string seen_by = "rank " + std::to_string(ranks.rank()) + " (host " + ranks.host() +
                              ") on the shared file system (ALVINN_SHARED_FS=1)";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(target, ec)) {
    return target.string() + ": the episode file that " + who + " recorded is not there, as " +
           seen_by + " sees it: do all ranks see one file system at this path? Run without " +
           "ALVINN_SHARED_FS to send the files over MPI";
  }
  std::string bytes;
  try {
    bytes = read_text_file(target, ~std::uintmax_t{0});
  } catch (const Error& e) {
    return std::string(e.what()) + " (" + seen_by + ")";
  }
  if (file_check_of(bytes) != check) {
    return target.string() + ": the episode file that " + who + " recorded is incomplete or " +
           "another file (" + file_check_of(bytes) + " bytes:checksum, " + who + " wrote " +
           std::string(check) + "), as " + seen_by + " sees it";
  }
  rank_traffic().shared_fs_bytes += bytes.size();
  if (target != local) write_file_atomically(local, bytes);
  return "";
}

}  // namespace

std::vector<EpisodeOutcome> run_across_ranks(const std::vector<std::uint64_t>& seeds, int workers,
                                             const EpisodeFn& fn, const ProgressFn& progress,
                                             const EpisodeFilesFn& files_of) {
  Ranks* ranks = process_ranks();
  if (ranks == nullptr || ranks->size() == 1) {
    return run_in_workers(seeds, workers, with_test_hook(fn, 0), progress);
  }
  const int rank = ranks->rank(), size = ranks->size();
  const int total = static_cast<int>(seeds.size());

  // This rank's share: episodes rank, rank + N, rank + 2N, ... (local index j = global j·N+r).
  std::vector<std::uint64_t> mine;
  for (int i = rank; i < total; i += size) mine.push_back(seeds[static_cast<std::size_t>(i)]);
  const auto global = [rank, size](int j) { return j * size + rank; };
  const EpisodeFn hooked = with_test_hook(fn, rank);
  const EpisodeFn local_fn = [&](int j, std::uint64_t seed, int attempt) {
    return hooked(global(j), seed, attempt);
  };
  int done = 0;
  const ProgressFn local_progress = [&](const EpisodeOutcome& o, int, int) {
    EpisodeOutcome g = o;
    g.index = global(o.index);
    ++done;
    if (progress) progress(g, done, total);
  };
  std::vector<EpisodeOutcome> local;
  std::string error;
  try {
    local = run_in_workers(mine, workers, local_fn, local_progress);
  } catch (const Error& e) {
    error = "rank " + std::to_string(rank) + " (host " + ranks->host() + "): " + e.what();
  }

  // Message: error ("" = none), host, then the outcomes with their files (or, on a shared
  // file system, the files' checks).
  const SharedPathFn& shared = shared_output_path();
  std::string msg;
  std::string body;
  try {
    for (EpisodeOutcome& o : local) {
      o.index = global(o.index);
      append_outcome(body, o, files_of, shared, rank);
    }
  } catch (const Error& e) {
    // A file this rank cannot read back or pass on: the others must still join the exchange.
    if (error.empty())
      error = "rank " + std::to_string(rank) + " (host " + ranks->host() + "): " + e.what();
    local.clear();
    body.clear();
  }
  append_field(msg, error);
  append_field(msg, ranks->host());
  append_field(msg, std::to_string(local.size()));
  msg += body;
  const auto t_exchange = std::chrono::steady_clock::now();
  const std::vector<std::string> all = ranks->all_gather(msg);
  rank_traffic().episode_exchange_ns +=
      static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     std::chrono::steady_clock::now() - t_exchange)
                                     .count());

  std::vector<EpisodeOutcome> out(seeds.size());
  std::string first_error;
  std::string check_error;  // shared file system: a file missing or not whole, as seen here
  std::vector<EpisodeOutcome> remote;
  for (int r = 0; r < size; ++r) {
    const std::string& m = all[static_cast<std::size_t>(r)];
    // An all-gather: this rank receives every other message and sends its own to each.
    rank_traffic().episode_bytes += r != rank ? m.size() : m.size() * (size - 1);
    std::string_view in = m;
    const std::string_view err = take_field(in);
    if (!err.empty() && first_error.empty()) first_error = std::string(err);
    const std::string_view host = take_field(in);
    const int n = std::stoi(std::string(take_field(in)));
    for (int k = 0; k < n; ++k) {
      const auto meta = nlohmann::json::parse(take_field(in));
      EpisodeOutcome o;
      o.index = meta.at("index").get<int>();
      o.seed = meta.at("seed").get<std::uint64_t>();
      o.ok = meta.at("ok").get<bool>();
      o.attempts = meta.at("attempts").get<int>();
      o.failures = meta.at("failures").get<std::vector<std::string>>();
      if (o.ok) o.result = episode_result_from_json(meta.at("result").get<std::string>());
      const int files = std::stoi(std::string(take_field(in)));
      if (r != rank) {
        std::vector<std::filesystem::path> paths;
        if (files > 0) paths = files_of(o.index);
        if (static_cast<int>(paths.size()) != files) {
          throw Error("ranks", "rank " + std::to_string(r) + " sent " + std::to_string(files) +
                                   " files of episode " + std::to_string(o.index) +
                                   ", this rank expects " + std::to_string(paths.size()));
        }
        for (const auto& p : paths) {
          const std::string_view field = take_field(in);
          if (!shared) {
            write_file_atomically(p, field);
          } else if (check_error.empty()) {
            check_error = take_shared_file(p, field, shared, r, host, *ranks);
          }
        }
      } else {
        for (int f = 0; f < files; ++f) take_field(in);
      }
      ALVINN_CHECK(o.index >= 0 && o.index < total && o.index % size == r);
      if (r != rank) remote.push_back(o);
      out[static_cast<std::size_t>(o.index)] = std::move(o);
    }
  }
  if (shared) {
    // Every rank learns whether every rank found every file (rank 0's finding first).
    const std::vector<std::string> checks = ranks->all_gather(check_error);
    for (const std::string& c : checks) {
      if (!c.empty()) {
        ranks_agreed_to_stop() = true;
        throw Error(c);
      }
    }
  }
  for (const EpisodeOutcome& o : remote) {
    ++done;
    if (progress) progress(o, done, total);
  }
  if (!first_error.empty()) {
    ranks_agreed_to_stop() = true;
    throw Error(first_error);
  }
  return out;
}

}  // namespace alvinn::drive
