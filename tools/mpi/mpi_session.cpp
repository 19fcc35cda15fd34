// The MPI layer over Open MPI: the process's ranks as MPI_COMM_WORLD.

#include "tools/mpi/mpi_session.h"

// The C API only: mpi.h would otherwise declare Open MPI's deprecated C++ bindings, which live
// in another library (libmpi_cxx).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>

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

class MpiRanks final : public Ranks {
 public:
  MpiRanks() {
    check(MPI_Comm_rank(MPI_COMM_WORLD, &rank_), "MPI_Comm_rank");
    check(MPI_Comm_size(MPI_COMM_WORLD, &size_), "MPI_Comm_size");
    char name[MPI_MAX_PROCESSOR_NAME];
    int len = 0;
    check(MPI_Get_processor_name(name, &len), "MPI_Get_processor_name");
    host_.assign(name, static_cast<std::size_t>(len));
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  const std::string& host() const override { return host_; }

  std::vector<std::string> all_gather(const std::string& mine) override {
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

  std::string broadcast(const std::string& data) override {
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
  if (g_ranks->size() > 1) set_process_ranks(g_ranks.get());
}

MpiSession::~MpiSession() {
  if (!started_) return;
  set_process_ranks(nullptr);
  MPI_Finalize();
  g_ranks.reset();
}

void MpiSession::abort_all(int code) {
  std::fflush(stdout);
  std::fflush(stderr);
  if (started_) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

}  // namespace alvinn::tools
