#include "drive/episodes/ranked_workers.h"

#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "common/error.h"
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

// One outcome and its files, as this rank sends it.
void append_outcome(std::string& out, const EpisodeOutcome& o, const EpisodeFilesFn& files_of) {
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
  for (const auto& f : files) append_field(out, read_text_file(f, ~std::uintmax_t{0}));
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

  // Message: error ("" = none), then the outcomes with their files.
  std::string msg;
  append_field(msg, error);
  append_field(msg, std::to_string(local.size()));
  for (EpisodeOutcome& o : local) {
    o.index = global(o.index);
    append_outcome(msg, o, files_of);
  }
  const std::vector<std::string> all = ranks->all_gather(msg);

  std::vector<EpisodeOutcome> out(seeds.size());
  std::string first_error;
  std::vector<EpisodeOutcome> remote;
  for (int r = 0; r < size; ++r) {
    const std::string& m = all[static_cast<std::size_t>(r)];
    // An all-gather: this rank receives every other message and sends its own to each.
    rank_traffic().episode_bytes += r != rank ? m.size() : m.size() * (size - 1);
    std::string_view in = m;
    const std::string_view err = take_field(in);
    if (!err.empty() && first_error.empty()) first_error = std::string(err);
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
        for (const auto& p : paths) write_file_atomically(p, take_field(in));
      } else {
        for (int f = 0; f < files; ++f) take_field(in);
      }
      ALVINN_CHECK(o.index >= 0 && o.index < total && o.index % size == r);
      if (r != rank) remote.push_back(o);
      out[static_cast<std::size_t>(o.index)] = std::move(o);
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
