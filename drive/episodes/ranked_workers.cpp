#include "drive/episodes/ranked_workers.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "common/error.h"
#include "common/hash.h"
#include "common/ranks.h"
#include "common/text_file.h"

namespace alvinn::drive {
namespace {

const char* getenv_nonempty(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? v : nullptr;
}

// The failure hook ALVINN_TEST_FAIL_RANK=R:K as (R, K), or (-1, -1) unset.
std::pair<int, int> hook_failure() {
  const char* v = getenv_nonempty("ALVINN_TEST_FAIL_RANK");
  if (v == nullptr) return {-1, -1};
  int r = -1, k = -1;
  if (std::sscanf(v, "%d:%d", &r, &k) != 2 || r < 0 || k < 0) {
    throw Error("ALVINN_TEST_FAIL_RANK", std::string("expected RANK:EPISODE, got '") + v + "'");
  }
  return {r, k};
}

// The episode index at which rank `rank` fails (the test hook), or -1.
int hook_failure_index(int rank) {
  const auto [r, k] = hook_failure();
  return r == rank ? k : -1;
}

// ALVINN_TEST_SLOW_EPISODE=K:S: (K, S), or (-1, 0) unset.
std::pair<int, double> hook_slow_episode() {
  const char* v = getenv_nonempty("ALVINN_TEST_SLOW_EPISODE");
  if (v == nullptr) return {-1, 0.0};
  int k = -1;
  double sec = 0;
  if (std::sscanf(v, "%d:%lf", &k, &sec) != 2 || k < 0 || !(sec >= 0 && sec <= 600)) {
    throw Error("ALVINN_TEST_SLOW_EPISODE",
                std::string("expected EPISODE:SECONDS (0..600), got '") + v + "'");
  }
  return {k, sec};
}

EpisodeFn with_test_hook(const EpisodeFn& fn, int rank) {
  const int fail_at = hook_failure_index(rank);
  const auto [slow_at, slow_s] = hook_slow_episode();
  if (fail_at < 0 && slow_at < 0) return fn;
  return [fn, fail_at, rank, slow_at = slow_at, slow_s = slow_s](int index, std::uint64_t seed,
                                                                 int attempt) {
    if (index == fail_at) {
      throw Error("test hook ALVINN_TEST_FAIL_RANK",
                  "rank " + std::to_string(rank) + " fails at episode " + std::to_string(index));
    }
    if (index == slow_at) std::this_thread::sleep_for(std::chrono::duration<double>(slow_s));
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
void append_outcome(std::string& out, const EpisodeOutcome& o, double seconds,
                    const EpisodeFilesFn& files_of, const SharedPathFn& shared, int rank) {
  nlohmann::json meta{{"index", o.index},
                      {"seed", o.seed},
                      {"ok", o.ok},
                      {"attempts", o.attempts},
                      {"failures", o.failures},
                      {"seconds", seconds},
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

// Seconds per metre of each kind of episode (EpisodeHint::kind), from this process's earlier
// batches: every rank updates it alike from the exchanged outcomes, in index order.
std::map<std::string, double>& seconds_per_m() {
  static std::map<std::string, double> rates;
  return rates;
}

// The queue's order: longest expected first (stable: index order among equals; all equal
// without hints).
std::vector<int> queue_order(int total, const std::vector<EpisodeHint>& hints) {
  std::vector<int> order(static_cast<std::size_t>(total));
  std::iota(order.begin(), order.end(), 0);
  if (hints.empty()) return order;
  const auto& rates = seconds_per_m();
  // A kind not seen yet costs the mean of those seen (1 s/m when none is).
  double unknown = 1.0;
  if (!rates.empty()) {
    double sum = 0;
    for (const auto& [kind, rate] : rates) sum += rate;
    unknown = sum / static_cast<double>(rates.size());
  }
  std::vector<double> cost(static_cast<std::size_t>(total));
  for (int i = 0; i < total; ++i) {
    const EpisodeHint& h = hints[static_cast<std::size_t>(i)];
    const auto it = rates.find(h.kind);
    cost[static_cast<std::size_t>(i)] =
        std::max(h.length_m, 0.0) * (it != rates.end() ? it->second : unknown);
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return cost[static_cast<std::size_t>(a)] > cost[static_cast<std::size_t>(b)];
  });
  return order;
}

// Learns the batch's seconds per metre by kind (`seconds` < 0: not run).
void learn_rates(const std::vector<EpisodeHint>& hints, const std::vector<double>& seconds) {
  if (hints.empty()) return;
  std::map<std::string, std::pair<double, double>> batch;  // kind -> (seconds, metres)
  for (std::size_t i = 0; i < seconds.size(); ++i) {
    if (seconds[i] < 0 || !(hints[i].length_m > 0)) continue;
    auto& [sec, m] = batch[hints[i].kind];
    sec += seconds[i];
    m += hints[i].length_m;
  }
  for (const auto& [kind, sm] : batch) seconds_per_m()[kind] = sm.first / sm.second;
}

// The plan of one batch, the same on every rank (no message): each rank's first episodes
// (`workers` each, dealt in queue order; the failure hook's episode first to its rank) and the
// rest of the queue, which rank 0 hands out. Without messages every episode is dealt.
struct QueuePlan {
  std::vector<std::deque<int>> first;  // per rank
  std::deque<int> rest;
};

QueuePlan plan_queue(int total, int size, int workers, const std::vector<EpisodeHint>& hints,
                     bool dynamic) {
  QueuePlan p;
  p.first.resize(static_cast<std::size_t>(size));
  std::vector<bool> dealt(static_cast<std::size_t>(total), false);
  const auto [pin_rank, pin_index] = hook_failure();
  if (pin_rank >= 0 && pin_rank < size && pin_index < total) {
    p.first[static_cast<std::size_t>(pin_rank)].push_back(pin_index);
    dealt[static_cast<std::size_t>(pin_index)] = true;
  }
  std::deque<int> order;
  for (int i : queue_order(total, hints)) {
    if (!dealt[static_cast<std::size_t>(i)]) order.push_back(i);
  }
  // Round-robin: rank 0, 1, ..., N−1, again, each up to `workers` (all, without messages).
  const std::size_t per_rank = dynamic ? static_cast<std::size_t>(workers) : order.size();
  for (bool any = true; any && !order.empty();) {
    any = false;
    for (auto& mine : p.first) {
      if (order.empty() || mine.size() >= per_rank) continue;
      mine.push_back(order.front());
      order.pop_front();
      any = true;
    }
  }
  p.rest = std::move(order);
  return p;
}

// This rank's side of the queue. Rank 0 hands out `rest` to the others' requests (serve(),
// between its own episodes, then drain() until every other rank has had its "none") and
// takes from it itself; another rank asks rank 0 whenever a worker is free.
class RankQueue final : public EpisodeSource {
 public:
  RankQueue(Ranks& ranks, QueuePlan plan, const std::vector<std::uint64_t>& seeds, bool dynamic)
      : ranks_(ranks),
        seeds_(seeds),
        mine_(std::move(plan.first[static_cast<std::size_t>(ranks.rank())])),
        rest_(std::move(plan.rest)),
        dynamic_(dynamic),
        finished_(static_cast<std::size_t>(ranks.size()), false) {
    finished_[0] = true;
  }

  std::optional<std::pair<int, std::uint64_t>> take() override {
    int index = -1;
    if (stopping_) {
      return std::nullopt;
    } else if (!mine_.empty()) {
      index = mine_.front();
      mine_.pop_front();
    } else if (!dynamic_) {
      return std::nullopt;
    } else if (ranks_.rank() == 0) {
      if (rest_.empty()) return std::nullopt;
      index = rest_.front();
      rest_.pop_front();
    } else {
      if (got_none_) return std::nullopt;
      const auto t0 = std::chrono::steady_clock::now();
      ranks_.send(0, "more");
      const auto reply = ranks_.receive(true);
      count_wait(t0);
      rank_traffic().episode_bytes += 4 + reply->second.size();
      if (reply->second == "none") {
        got_none_ = true;
        return std::nullopt;
      }
      index = std::stoi(reply->second);
      ALVINN_CHECK(index >= 0 && index < static_cast<int>(seeds_.size()));
    }
    started_[index] = std::chrono::steady_clock::now();
    return std::make_pair(index, seeds_[static_cast<std::size_t>(index)]);
  }

  int serve_every_ms() const override { return dynamic_ && ranks_.rank() == 0 ? 2 : -1; }
  void serve() override {
    while (auto m = ranks_.receive(false)) answer(m->first, m->second);
  }

  // Rank 0, after its own episodes: answers until every other rank is done with the batch.
  void drain() {
    if (!dynamic_ || ranks_.rank() != 0) return;
    while (std::find(finished_.begin(), finished_.end(), false) != finished_.end()) {
      const auto m = ranks_.receive(true);
      answer(m->first, m->second);
    }
  }

  // After an error on this rank: rank 0 hands out no more; another rank tells rank 0 that it
  // asks for no more (unless rank 0 already said "none": then rank 0 waits for nothing more).
  void stop() {
    stopping_ = true;
    if (dynamic_ && ranks_.rank() != 0 && !got_none_) {
      got_none_ = true;
      ranks_.send(0, "stop");
    }
  }

  // Seconds since episode `index` was taken here.
  double seconds_of(int index) const {
    const auto it = started_.find(index);
    if (it == started_.end()) return -1;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second).count();
  }

 private:
  void answer(int from, const std::string& what) {
    ALVINN_CHECK(from > 0 && from < ranks_.size() && !finished_[static_cast<std::size_t>(from)]);
    rank_traffic().episode_bytes += what.size();
    if (what == "stop") {
      stopping_ = true;
      finished_[static_cast<std::size_t>(from)] = true;
      return;
    }
    ALVINN_CHECK(what == "more");
    std::string reply = "none";
    if (!stopping_ && !rest_.empty()) {
      reply = std::to_string(rest_.front());
      rest_.pop_front();
    } else {
      finished_[static_cast<std::size_t>(from)] = true;
    }
    ranks_.send(from, reply);
    rank_traffic().episode_bytes += reply.size();
  }
  static void count_wait(std::chrono::steady_clock::time_point t0) {
    rank_traffic().queue_wait_ns += static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0)
            .count());
  }

  Ranks& ranks_;
  const std::vector<std::uint64_t>& seeds_;
  std::deque<int> mine_;  // this rank's first episodes (all of them, without messages)
  std::deque<int> rest_;  // rank 0: the queue after everyone's first episodes
  bool dynamic_;
  bool stopping_ = false;
  bool got_none_ = false;       // another rank: rank 0 has no more for it
  std::vector<bool> finished_;  // rank 0: ranks that asked for no more, or were told "none"
  std::map<int, std::chrono::steady_clock::time_point> started_;
};

}  // namespace

EpisodeHint hint_of(const EpisodeSpec& spec) {
  EpisodeHint h;
  if (spec.scenario == nullptr) return h;
  const int traffic = spec.traffic >= 0 ? spec.traffic : spec.scenario->traffic_vehicles;
  h.kind = spec.scenario->name + " traffic " + std::to_string(traffic);
  h.length_m = spec.length_m >= 0 ? spec.length_m : spec.scenario->length_m;
  return h;
}

std::vector<EpisodeOutcome> run_across_ranks(const std::vector<std::uint64_t>& seeds, int workers,
                                             const EpisodeFn& fn, const ProgressFn& progress,
                                             const EpisodeFilesFn& files_of,
                                             const std::vector<EpisodeHint>& hints) {
  ALVINN_CHECK(hints.empty() || hints.size() == seeds.size());
  Ranks* ranks = process_ranks();
  if (ranks == nullptr || ranks->size() == 1) {
    return run_in_workers(seeds, workers, with_test_hook(fn, 0), progress);
  }
  const int rank = ranks->rank(), size = ranks->size();
  const int total = static_cast<int>(seeds.size());
  const bool dynamic = ranks->has_messages();
  RankQueue queue(*ranks, plan_queue(total, size, workers, hints, dynamic), seeds, dynamic);

  const EpisodeFn hooked = with_test_hook(fn, rank);
  // This rank's finished episodes (kept as they finish: an error later still delivers them)
  // and their seconds.
  std::vector<EpisodeOutcome> local;
  std::vector<double> local_seconds;
  int done = 0;
  const ProgressFn local_progress = [&](const EpisodeOutcome& o, int, int) {
    local.push_back(o);
    local_seconds.push_back(queue.seconds_of(o.index));
    ++done;
    if (progress) progress(o, done, total);
  };
  std::string error;
  try {
    run_from_source(queue, workers, hooked, local_progress, total);
  } catch (const Error& e) {
    error = "rank " + std::to_string(rank) + " (host " + ranks->host() + "): " + e.what();
    queue.stop();
  }
  queue.drain();
  rank_traffic().episodes_run += local.size();

  // Message: error ("" = none), host, then the outcomes with their files (or, on a shared
  // file system, the files' checks).
  const SharedPathFn& shared = shared_output_path();
  std::string msg;
  std::string body;
  try {
    for (std::size_t k = 0; k < local.size(); ++k) {
      append_outcome(body, local[k], local_seconds[k], files_of, shared, rank);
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
  for (int i = 0; i < total; ++i) {
    out[static_cast<std::size_t>(i)].index = i;
    out[static_cast<std::size_t>(i)].seed = seeds[static_cast<std::size_t>(i)];
  }
  std::vector<double> seconds(seeds.size(), -1.0);
  std::vector<bool> seen(seeds.size(), false);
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
      ALVINN_CHECK(o.index >= 0 && o.index < total && !seen[static_cast<std::size_t>(o.index)]);
      ALVINN_CHECK(o.seed == seeds[static_cast<std::size_t>(o.index)]);
      seen[static_cast<std::size_t>(o.index)] = true;
      seconds[static_cast<std::size_t>(o.index)] = meta.at("seconds").get<double>();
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
      if (r != rank) remote.push_back(o);
      out[static_cast<std::size_t>(o.index)] = std::move(o);
    }
  }
  // Without an error every episode ran somewhere, once.
  ALVINN_CHECK(!first_error.empty() || std::find(seen.begin(), seen.end(), false) == seen.end());
  learn_rates(hints, seconds);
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
  std::sort(remote.begin(), remote.end(),
            [](const EpisodeOutcome& a, const EpisodeOutcome& b) { return a.index < b.index; });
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
