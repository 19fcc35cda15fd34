// The MPI layer of a build without MPI (ALVINN_MPI=OFF or no libopenmpi-dev): one process.

#include <cstdlib>

#include "common/error.h"
#include "tools/mpi/mpi_session.h"
#include "tools/mpi/rank_env.h"

namespace alvinn::tools {

bool launched_as_ranks() { return launched_rank_count() > 1; }
bool built_with_mpi() { return false; }

MpiSession::MpiSession(int*, char***) {
  if (launched_as_ranks()) {
    throw Error("mpirun",
                "this alvinn was built without MPI (ALVINN_MPI=OFF or no libopenmpi-dev "
                "at configure time), so it cannot run as " +
                    std::to_string(launched_rank_count()) +
                    " ranks: install libopenmpi-dev (tools/install-deps.sh), "
                    "reconfigure, rebuild, or run without mpirun");
  }
}

MpiSession::~MpiSession() = default;

void MpiSession::abort_all(int code) { std::exit(code); }

std::optional<std::vector<std::uint64_t>> MpiSession::gather_errors(std::uint64_t, double) {
  return std::nullopt;
}

}  // namespace alvinn::tools
