#pragma once
// The processes of one run across hosts (MPI ranks), as a seam that knows nothing of MPI: the
// MPI layer (tools/mpi/) implements it and installs it once at start-up; every module may ask
// for it (drive/ spreads episodes over ranks with it). Without MPI, or under `mpirun -np 1`,
// there is no installed Ranks and process_ranks() returns null: one process, the plain paths.
//
// Every exchange is collective: all ranks must call it in the same order (the program runs the
// same steps on every rank: SPMD), and its result is the same on every rank.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace alvinn {

class Ranks {
 public:
  virtual ~Ranks() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // This rank's host name (for error messages).
  virtual const std::string& host() const = 0;
  // Every rank passes `mine`; returns all ranks' blobs in rank order (on every rank).
  virtual std::vector<std::string> all_gather(const std::string& mine) = 0;
  // Rank 0's `data` on every rank (the others' argument is ignored).
  virtual std::string broadcast(const std::string& data) = 0;
  // Every rank passes `bytes` bytes at `mine` (the same count on every rank); `all` receives
  // size() × bytes, rank r's at r·bytes: one collective into the caller's buffer, for the
  // per-step exchanges of training (no allocation). This default goes through all_gather.
  virtual void all_gather_fixed(const void* mine, std::size_t bytes, void* all);

  // Point-to-point messages, for rank 0's queue of episodes (drive/episodes/ranked_workers.h),
  // apart from the collectives (they never meet them). A Ranks without them (the default;
  // in-process stand-ins) says false here, and its callers keep to collectives.
  virtual bool has_messages() const { return false; }
  // Sends `data` to rank `to`; returns once the data may be reused. Throws alvinn::Error.
  virtual void send(int to, const std::string& data);
  // The next message to this rank from any rank, as (from, data): waits for one when `wait`,
  // else returns nullopt when none is there. Throws alvinn::Error.
  virtual std::optional<std::pair<int, std::string>> receive(bool wait);
};

// The installed ranks, or null (one process). Not owned.
Ranks* process_ranks();
// Installs (or, with null, removes) the process's ranks: once, from main, before any work.
void set_process_ranks(Ranks* ranks);
// This process's rank (0 without ranks) and the number of ranks (1 without).
int process_rank();
int process_rank_count();

// What crossed between ranks in this process [bytes], counted by the callers of the exchanges
// (sent + received by this rank): rank 0 prints it in the command's summary. Atomic: ranks
// stood in for by threads (tests) count into the same process.
struct RankTraffic {
  std::atomic<std::uint64_t> episode_bytes{0};    // episode files and results
  std::atomic<std::uint64_t> gradient_bytes{0};   // training gradients
  std::atomic<std::uint64_t> sync_bytes{0};       // run-folder snapshots (--resume, appending)
  std::atomic<std::uint64_t> gradient_steps{0};   // training steps whose gradients crossed
  std::atomic<std::uint64_t> shared_fs_bytes{0};  // files passed through a shared file system
  // Time inside the exchanges [ns] (waiting for the other ranks, then moving the bytes): all
  // of them (counted by the Ranks), and those after a batch of episodes (by their caller).
  // A rank that waits long there was idle while another worked.
  std::atomic<std::uint64_t> exchange_ns{0};
  std::atomic<std::uint64_t> episode_exchange_ns{0};
  // Episodes this rank ran (rank 0's queue hands them to whichever rank is free) and the time
  // it waited for rank 0 to hand it the next one [ns].
  std::atomic<std::uint64_t> episodes_run{0};
  std::atomic<std::uint64_t> queue_wait_ns{0};
  // Training over ranks: time in the per-step gradient exchanges (waiting for the other
  // ranks' parts, then moving them) and in the per-epoch validation (this rank's part) [ns].
  std::atomic<std::uint64_t> gradient_exchange_ns{0};
  std::atomic<std::uint64_t> validation_ns{0};
};
RankTraffic& rank_traffic();

// Set when the ranks agreed to stop on an error that every rank throws (a rank's episode
// failed: all of them know it); main then ends every rank cleanly instead of aborting.
bool& ranks_agreed_to_stop();

// A shared file system (ALVINN_SHARED_FS=1, tools/mpi/rank_folders.h): the path of rank 0's
// output (on the file system every rank sees) for this rank's own output path `local`; empty
// (the default) when the ranks share none, and the episode files then cross as bytes in the
// exchanges. Installed once, from main, before any work, on every rank alike.
using SharedPathFn = std::function<std::string(const std::string& local)>;
void set_shared_output_path(SharedPathFn fn);
const SharedPathFn& shared_output_path();

// Length-prefixed fields, the one wire format of the exchanges: append `field` to `out`;
// take the next field off the front of `in` (alvinn::Error when `in` is cut short).
void append_field(std::string& out, std::string_view field);
std::string_view take_field(std::string_view& in);

}  // namespace alvinn
