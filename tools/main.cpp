// alvinn: teach a car to drive from 30x32 camera images (ALVINN, 1989) with behaviour
// cloning and DAgger, inside SUMO traffic. One try/catch for the whole program.

#include <fcntl.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <string>

#include "common/error.h"
#include "common/hash.h"
#include "common/ranks.h"
#include "nets/isa.h"
#include "tools/commands.h"
#include "tools/mpi/mpi_session.h"
#include "tools/mpi/rank_folders.h"

namespace {

// The descriptor of this rank's own stderr (rank > 0 sends its stdout and stderr to
// /dev/null: progress and the summary come from rank 0 only), for its error message.
int g_error_fd = 2;

// The name of the subcommand in argv ("" when none is given).
std::string subcommand_of(const CLI::App& app, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    for (const CLI::App* sub : app.get_subcommands({})) {
      if (sub->get_name() == argv[i]) return argv[i];
    }
  }
  return "";
}

// Under ranks, every rank but 0 writes nothing to the terminal.
void quiet_other_ranks() {
  if (alvinn::process_rank() == 0) return;
  std::fflush(stdout);
  std::fflush(stderr);
  g_error_fd = dup(2);
  const int null = open("/dev/null", O_WRONLY);
  if (null >= 0) {
    dup2(null, 1);
    dup2(null, 2);
    close(null);
  }
}

// How long a failed rank waits to learn whether every rank failed [s] (they fail at the same
// step, a moment apart; a rank that fails alone ends the run this much later).
constexpr double kErrorAgreementSeconds = 10;

// Reports an error and gives main's exit code. Under ranks: an error that every rank throws
// alike (the ranks agreed to stop) is printed by rank 0 and each rank ends cleanly; so is one
// that every rank hits on its own (a bad option, a missing input: the ranks run the same
// steps), found by comparing the messages' hashes, each rank saying its own only when it
// differs from rank 0's; an error of this rank alone is printed with its rank and host and
// ends every rank (MPI_Abort), so that none waits for it forever.
int report(alvinn::tools::MpiSession* mpi, int code, const std::string& message) {
  if (alvinn::process_rank_count() > 1 && !alvinn::ranks_agreed_to_stop()) {
    const alvinn::Ranks& r = *alvinn::process_ranks();
    // The path of rank 0's output, not of this rank's replica of it.
    const std::string text = alvinn::tools::without_replica_root(message);
    const auto all = mpi->gather_errors(alvinn::fnv1a64_text(text), kErrorAgreementSeconds);
    if (all) {
      const auto me = static_cast<std::size_t>(r.rank());
      if (me == 0) {
        std::fprintf(stderr, "alvinn: %s\n", text.c_str());
      } else if ((*all)[me] != (*all)[0]) {
        dprintf(g_error_fd, "alvinn: error on rank %d of %d (host %s): %s\n", r.rank(), r.size(),
                r.host().c_str(), text.c_str());
      }
      return code;
    }
    dprintf(g_error_fd, "alvinn: error on rank %d of %d (host %s): %s\n", r.rank(), r.size(),
            r.host().c_str(), text.c_str());
    mpi->abort_all(code);
  }
  const std::string& text = message;
  if (alvinn::process_rank() == 0) std::fprintf(stderr, "alvinn: %s\n", text.c_str());
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "alvinn: learn to steer from a 30x32 camera image (ALVINN) in SUMO traffic, with "
      "behaviour cloning and DAgger"};
  // "alvinn 0.1.0 (kernels: avx512; available: avx512 avx2 eigen)": which kernel backend
  // this process uses (nets/isa.h; a bad ALVINN_ISA is reported as an error).
  app.set_version_flag("--version", [] {
    return std::string("alvinn ") + ALVINN_VERSION + " (" + alvinn::nets::kernels_summary() + ")";
  });
  app.require_subcommand(1);
  app.fallthrough(false);
  // In the order of the workflow: tracks, driving, camera, data, learning, outputs.
  alvinn::tools::register_scenarios(app);
  alvinn::tools::register_drive(app);
  alvinn::tools::register_net(app);
  alvinn::tools::register_render(app);
  alvinn::tools::register_collect(app);
  alvinn::tools::register_train(app);
  alvinn::tools::register_dagger(app);
  alvinn::tools::register_video(app);
  alvinn::tools::register_export(app);
  alvinn::tools::register_dataset(app);
  alvinn::tools::register_bench(app);
  alvinn::tools::register_leaderboard(app);

  std::unique_ptr<alvinn::tools::MpiSession> mpi;
  try {
    // A bad ALVINN_ISA stops every command here, before any work, with its message.
    alvinn::nets::active_isa();
    // Under mpirun -np N > 1: MPI and the ranks (a build without MPI refuses here).
    mpi = std::make_unique<alvinn::tools::MpiSession>(&argc, &argv);
    if (alvinn::process_rank_count() > 1) {
      alvinn::tools::check_command_runs_across_ranks(subcommand_of(app, argc, argv));
      quiet_other_ranks();
      // ALVINN_SHARED_FS: the ranks agree on it before any work.
      alvinn::tools::setup_shared_filesystem();
    }
    app.parse(argc, argv);
    std::fputs(alvinn::tools::rank_traffic_summary().c_str(), stderr);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);  // alike on every rank: each ends cleanly
  } catch (const alvinn::Error& e) {
    return report(mpi.get(), 1, std::string("error: ") + e.what());
  } catch (const std::filesystem::filesystem_error& e) {
    // The environment's refusal (a folder that cannot be made, a full disk), not a bug:
    // said like any other error about a file. Commands check their outputs first, so this is
    // the safety net, not the way.
    return report(mpi.get(), 1,
                  std::string("error: ") + (e.path1().empty() ? "file system" : e.path1().c_str()) +
                      ": " + e.code().message());
  } catch (const std::exception& e) {
    return report(mpi.get(), 2, std::string("unexpected error: ") + e.what());
  }
  return alvinn::tools::exit_code();
}
