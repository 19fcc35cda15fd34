// The MPI layer over Open MPI: the process's ranks as MPI_COMM_WORLD.

#include "tools/mpi/mpi_session.h"

// The C API only: mpi.h would otherwise declare Open MPI's deprecated C++ bindings, which live
// in another library (libmpi_cxx).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "common/error.h"
#include "common/ranks.h"
#include "tools/mpi/rank_env.h"

namespace alvinn::tools {
namespace {

// MPI counts are ints: big blobs go in pieces of at most this many bytes.
constexpr std::uint64_t kPiece = std::uint64_t{1} << 30;

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) {
    char text[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(rc, text, &len);
    throw Error("MPI", std::string(what) + " failed: " + std::string(text, len));
  }
}

// Adds the time of its scope to rank_traffic().exchange_ns.
struct Timed {
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  Timed() = default;
  Timed(const Timed&) = delete;
  Timed& operator=(const Timed&) = delete;
  ~Timed() {
    rank_traffic().exchange_ns += static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0)
            .count());
  }
};

class MpiRanks final : public Ranks {
 public:
  MpiRanks() {
    check(MPI_Comm_rank(MPI_COMM_WORLD, &rank_), "MPI_Comm_rank");
    check(MPI_Comm_size(MPI_COMM_WORLD, &size_), "MPI_Comm_size");
    char name[MPI_MAX_PROCESSOR_NAME];
    int len = 0;
    check(MPI_Get_processor_name(name, &len), "MPI_Get_processor_name");
    host_.assign(name, static_cast<std::size_t>(len));
    // The queue's messages on a communicator of their own: they never meet a collective's.
    check(MPI_Comm_dup(MPI_COMM_WORLD, &queue_), "MPI_Comm_dup");
  }
  // Before MPI_Finalize (every rank ends through it alike).
  void close() {
    if (queue_ != MPI_COMM_NULL) MPI_Comm_free(&queue_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  const std::string& host() const override { return host_; }

  std::vector<std::string> all_gather(const std::string& mine) override {
    const Timed timed;
    const std::uint64_t n = mine.size();
    std::vector<std::uint64_t> sizes(static_cast<std::size_t>(size_));
    check(MPI_Allgather(&n, 1, MPI_UINT64_T, sizes.data(), 1, MPI_UINT64_T, MPI_COMM_WORLD),
          "MPI_Allgather");
    std::vector<std::string> out(static_cast<std::size_t>(size_));
    for (int r = 0; r < size_; ++r) out[static_cast<std::size_t>(r)].resize(sizes[r]);
    const std::uint64_t longest = *std::max_element(sizes.begin(), sizes.end());
    // Round k moves bytes [k·kPiece, (k+1)·kPiece) of every blob.
    std::vector<char> buf;
    std::vector<int> counts(static_cast<std::size_t>(size_)), displs(counts.size());
    for (std::uint64_t at = 0; at < longest; at += kPiece) {
      int total = 0;
      for (int r = 0; r < size_; ++r) {
        const std::uint64_t left = sizes[r] > at ? sizes[r] - at : 0;
        counts[r] = static_cast<int>(std::min(left, kPiece));
        displs[r] = total;
        total += counts[r];
      }
      buf.resize(static_cast<std::size_t>(total));
      const int my = counts[rank_];
      check(MPI_Allgatherv(mine.data() + std::min<std::uint64_t>(at, n), my, MPI_BYTE, buf.data(),
                           counts.data(), displs.data(), MPI_BYTE, MPI_COMM_WORLD),
            "MPI_Allgatherv");
      for (int r = 0; r < size_; ++r) {
        std::copy_n(buf.data() + displs[r], counts[r], out[r].data() + at);
      }
    }
    return out;
  }

  void all_gather_fixed(const void* mine, std::size_t bytes, void* all) override {
    if (bytes > static_cast<std::size_t>(INT32_MAX)) {
      Ranks::all_gather_fixed(mine, bytes, all);
      return;
    }
    const Timed timed;
    const int n = static_cast<int>(bytes);
    check(MPI_Allgather(mine, n, MPI_BYTE, all, n, MPI_BYTE, MPI_COMM_WORLD), "MPI_Allgather");
  }

  bool has_messages() const override { return true; }

  void send(int to, const std::string& data) override {
    if (data.size() > static_cast<std::size_t>(INT32_MAX))
      throw Error("MPI", "a message of " + std::to_string(data.size()) + " bytes is too long");
    check(MPI_Send(data.data(), static_cast<int>(data.size()), MPI_BYTE, to, 0, queue_),
          "MPI_Send");
  }

  std::optional<std::pair<int, std::string>> receive(bool wait) override {
    MPI_Status st;
    if (wait) {
      const Timed timed;  // waiting for another rank, as in the collectives
      check(MPI_Probe(MPI_ANY_SOURCE, 0, queue_, &st), "MPI_Probe");
    } else {
      int there = 0;
      check(MPI_Iprobe(MPI_ANY_SOURCE, 0, queue_, &there, &st), "MPI_Iprobe");
      if (!there) return std::nullopt;
    }
    int n = 0;
    check(MPI_Get_count(&st, MPI_BYTE, &n), "MPI_Get_count");
    std::string data(static_cast<std::size_t>(n), '\0');
    check(MPI_Recv(data.data(), n, MPI_BYTE, st.MPI_SOURCE, 0, queue_, MPI_STATUS_IGNORE),
          "MPI_Recv");
    return std::make_pair(static_cast<int>(st.MPI_SOURCE), std::move(data));
  }

  std::string broadcast(const std::string& data) override {
    const Timed timed;
    std::uint64_t n = rank_ == 0 ? data.size() : 0;
    check(MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD), "MPI_Bcast");
    std::string out = rank_ == 0 ? data : std::string(n, '\0');
    for (std::uint64_t at = 0; at < n; at += kPiece) {
      check(MPI_Bcast(out.data() + at, static_cast<int>(std::min(n - at, kPiece)), MPI_BYTE, 0,
                      MPI_COMM_WORLD),
            "MPI_Bcast");
    }
    return out;
  }

 private:
  int rank_ = 0, size_ = 1;
  std::string host_;
  MPI_Comm queue_ = MPI_COMM_NULL;
};

std::unique_ptr<MpiRanks> g_ranks;

}  // namespace

bool launched_as_ranks() { return launched_rank_count() > 1; }
bool built_with_mpi() { return true; }

MpiSession::MpiSession(int* argc, char*** argv) {
  if (!launched_as_ranks()) return;
  // Episodes run in forked worker processes that never call MPI (workers.h); MPI itself is
  // used from the main thread only.
  check(MPI_Init(argc, argv), "MPI_Init");
  started_ = true;
  // Errors come back as return codes (check()), not as MPI's own abort.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  g_ranks = std::make_unique<MpiRanks>();
  auto* comm = new MPI_Comm(MPI_COMM_NULL);
  error_comm_ = comm;
  check(MPI_Comm_dup(MPI_COMM_WORLD, comm), "MPI_Comm_dup");
  if (g_ranks->size() > 1) set_process_ranks(g_ranks.get());
}

MpiSession::~MpiSession() {
  if (!started_) return;
  set_process_ranks(nullptr);
  if (auto* comm = static_cast<MPI_Comm*>(error_comm_)) {
    // Not freed when a gather_errors is left pending (the run ends with MPI_Abort then).
    if (!error_pending_ && *comm != MPI_COMM_NULL) MPI_Comm_free(comm);
    delete comm;
    error_comm_ = nullptr;
  }
  if (g_ranks) g_ranks->close();
  MPI_Finalize();
  g_ranks.reset();
}

std::optional<std::vector<std::uint64_t>> MpiSession::gather_errors(std::uint64_t mine,
                                                                    double timeout_s) {
  auto* comm = static_cast<MPI_Comm*>(error_comm_);
  if (!started_ || comm == nullptr || *comm == MPI_COMM_NULL || g_ranks->size() < 2) {
    return std::nullopt;
  }
  // Kept alive past a timeout: the request may still write into them until MPI_Abort.
  static std::uint64_t send;
  static std::vector<std::uint64_t> all;
  send = mine;
  all.assign(static_cast<std::size_t>(g_ranks->size()), 0);
  MPI_Request req = MPI_REQUEST_NULL;
  if (MPI_Iallgather(&send, 1, MPI_UINT64_T, all.data(), 1, MPI_UINT64_T, *comm, &req) !=
      MPI_SUCCESS) {
    return std::nullopt;
  }
  error_pending_ = true;
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000));
  for (;;) {
    int done = 0;
    if (MPI_Test(&req, &done, MPI_STATUS_IGNORE) != MPI_SUCCESS) return std::nullopt;
    if (done) break;
    if (std::chrono::steady_clock::now() > until) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  error_pending_ = false;
  return all;
}

void MpiSession::abort_all(int code) {
  std::fflush(stdout);
  std::fflush(stderr);
  if (started_) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

}  // namespace alvinn::tools
