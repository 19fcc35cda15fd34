// `alvinn collect`: records episodes of the expert, a network, or their beta-mixture on a
// scenario into a dataset folder (HDF5 episode files + manifest), each in a worker process;
// the expert labels every visited frame. Optionally renders recovery views.

#include <stdlib.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "common/error.h"
#include "common/problems.h"
#include "common/steering_bins.h"
#include "datasets/manifest.h"
#include "drive/episodes/rollout.h"
#include "drive/world/scenario.h"
#include "tools/cli_options.h"
#include "tools/commands.h"
#include "tools/mpi/rank_folders.h"
#include "tools/scratch_dir.h"

namespace fs = std::filesystem;

namespace alvinn::tools {
namespace {

struct CollectArgs {
  std::string scenario = drive::default_scenario_name();
  NetworkChoice network;
  std::string policy = "expert";
  double beta = -1;  // default: 1 for the expert, 0 for a model
  int episodes = 1;
  std::string out;
  int workers = 1;
  std::uint64_t seed = 1;
  double length_m = -1;
  int traffic = -1;
  bool recovery = false;
  std::string bin_layout = "default";  // labels' bins when the expert drives alone
};

void run_collect(const CollectArgs& a) {
  Problems problems;
  problems.need(!a.out.empty(), "--out DATA is required");
  const bool expert = a.policy == "expert";
  problems.need(expert || fs::exists(a.policy), "--policy: no such model file: " + a.policy);
  const double beta = a.beta >= 0 ? a.beta : (expert ? 1.0 : 0.0);
  problems.need(!expert || a.beta < 0 || a.beta >= 1, "--beta < 1 needs a model as --policy");
  const std::optional<BinLayout> bins = bin_layout_named(a.bin_layout);
  problems.need(bins.has_value(),
                "--bin-layout '" + a.bin_layout + "': expected default, junction or turns");
  problems.throw_if_any("alvinn collect");
  // Under MPI ranks: rank 0 writes a.out, the others a replica of it (tools/mpi/rank_folders.h).
  const std::string out = rank_local_path(a.out);
  sync_folder_from_rank0(a.out, out);
  ScratchDir work("collect");
  const drive::Scenario scenario =
      prepare_chosen_scenario(a.scenario, a.network, a.traffic, a.seed, work.path());
  const drive::RecoveryConfig recovery;

  // Named after what the folder already counts (record_episodes); an episode it counts
  // already (same plan: scenario, seed, settings) is not recorded twice.
  std::vector<drive::PlannedEpisode> plan;
  for (int i = 0; i < a.episodes; ++i)
    plan.push_back({"", 0, a.seed + static_cast<std::uint64_t>(i)});
  std::fprintf(stderr, "collecting %d episode(s) of %s (beta %.3g) on %s into %s\n", a.episodes,
               a.policy.c_str(), beta, scenario.name.c_str(), a.out.c_str());
  drive::record_episodes(out, plan, a.workers, "collect", [&](const drive::PlannedEpisode& p) {
    drive::RolloutJob job;
    job.episode.scenario = &scenario;
    job.episode.driver = {expert ? "" : a.policy, beta};
    job.episode.length_m = a.length_m;
    job.episode.traffic = a.traffic;
    job.episode.recovery = a.recovery ? &recovery : nullptr;
    job.episode.label_bins = bins;
    job.dataset_dir = out;
    job.file_name = p.file;
    return job;
  });
  const auto m = datasets::read_manifest(out);
  std::printf("%s: %zu episodes, %zu frames\n", a.out.c_str(), m.episodes.size(), m.total_steps());
}

}  // namespace

void register_collect(CLI::App& app) {
  auto a = std::make_shared<CollectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "collect", "Record labelled camera episodes (expert, model or beta-mixture) into a dataset");
  add_scenario_option(cmd, a->scenario);
  add_network_options(cmd, a->network);
  add_policy_option(cmd, a->policy);
  cmd->add_option("--beta", a->beta,
                  "Probability that the expert drives a step (default 1 for expert, 0 for a model)")
      ->check(in_range(Range::closed(0, 1)));
  add_episodes_option(cmd, a->episodes);
  add_out_option(cmd, a->out, "Dataset folder (created; new episodes are appended)", true);
  add_workers_option(cmd, a->workers);
  add_seed_option(cmd, a->seed);
  add_length_option(cmd, a->length_m);
  add_traffic_option(cmd, a->traffic);
  add_recovery_flag(cmd, a->recovery,
                    "Also render recovery views (shifted +-0.6 m, rotated +-6 deg) every 4th step");
  cmd->add_option("--bin-layout", a->bin_layout,
                  "Steering bins of the labels when the expert drives alone: default (30 to "
                  "+-0.03 1/m), junction (40 to +-0.125 1/m, warped) or turns (46 to +-0.2 1/m, "
                  "warped; a model's own bins win)");
  cmd->callback([a] { run_collect(*a); });
}

}  // namespace alvinn::tools
