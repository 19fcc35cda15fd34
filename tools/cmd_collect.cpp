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
#include "datasets/manifest.h"
#include "drive/episodes/rollout.h"
#include "drive/world/scenario.h"
#include "tools/commands.h"
#include "tools/scratch_dir.h"

namespace fs = std::filesystem;

namespace alvinn::tools {
namespace {

struct CollectArgs {
  std::string scenario = drive::default_scenario_name();
  std::string policy = "expert";
  double beta = -1;  // default: 1 for the expert, 0 for a model
  int episodes = 1;
  std::string out;
  int workers = 1;
  std::uint64_t seed = 1;
  double length_m = -1;
  int traffic = -1;
  bool recovery = false;
};

void run_collect(const CollectArgs& a) {
  std::vector<std::string> problems;
  if (a.episodes < 1) problems.push_back("--episodes must be at least 1");
  if (a.workers < 1) problems.push_back("--workers must be at least 1");
  if (a.out.empty()) problems.push_back("--out DATA is required");
  const bool expert = a.policy == "expert";
  if (!expert && !fs::exists(a.policy))
    problems.push_back("--policy: no such model file: " + a.policy);
  const double beta = a.beta >= 0 ? a.beta : (expert ? 1.0 : 0.0);
  if (beta > 1) problems.push_back("--beta must be in [0, 1]");
  if (expert && a.beta >= 0 && a.beta < 1)
    problems.push_back("--beta < 1 needs a model as --policy");
  if (!problems.empty()) {
    std::string msg;
    for (const auto& p : problems) msg += (msg.empty() ? "" : "; ") + p;
    throw Error("alvinn collect", msg);
  }
  ScratchDir work("collect");
  const drive::Scenario scenario = drive::build_network(
      drive::resolve_scenario(a.scenario, work.path()), (fs::path(work.path()) / "net").string());
  const drive::RecoveryConfig recovery;

  // Continue numbering after what the folder already counts.
  std::size_t first = 0;
  if (fs::exists(fs::path(a.out) / datasets::kManifestName)) {
    first = datasets::read_manifest(a.out).episodes.size();
  }
  std::vector<drive::PlannedEpisode> plan;
  for (int i = 0; i < a.episodes; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "episode_%06zu.h5", first + i);
    plan.push_back({name, 0, a.seed + static_cast<std::uint64_t>(i)});
  }
  std::fprintf(stderr, "collecting %d episode(s) of %s (beta %.3g) on %s into %s\n", a.episodes,
               a.policy.c_str(), beta, scenario.name.c_str(), a.out.c_str());
  drive::record_episodes(a.out, plan, a.workers, "collect", [&](const drive::PlannedEpisode& p) {
    drive::RolloutJob job;
    job.scenario = &scenario;
    job.model_file = expert ? "" : a.policy;
    job.beta = beta;
    job.length_m = a.length_m;
    job.traffic = a.traffic;
    job.dataset_dir = a.out;
    job.file_name = p.file;
    job.recovery = a.recovery ? &recovery : nullptr;
    return job;
  });
  const auto m = datasets::read_manifest(a.out);
  std::printf("%s: %zu episodes, %zu frames\n", a.out.c_str(), m.episodes.size(), m.total_steps());
}

}  // namespace

void register_collect(CLI::App& app) {
  auto a = std::make_shared<CollectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "collect", "Record labelled camera episodes (expert, model or beta-mixture) into a dataset");
  cmd->add_option("--scenario", a->scenario, "Built-in scenario name or scenario TOML file")
      ->capture_default_str();
  cmd->add_option("--policy", a->policy, "'expert' or a model file (MODEL.alv)")
      ->capture_default_str();
  cmd->add_option(
      "--beta", a->beta,
      "Probability that the expert drives a step (default 1 for expert, 0 for a model)");
  cmd->add_option("--episodes", a->episodes, "Number of episodes")->capture_default_str();
  cmd->add_option("--out", a->out, "Dataset folder (created; new episodes are appended)")
      ->required();
  cmd->add_option("--workers", a->workers, "Worker processes")->capture_default_str();
  cmd->add_option("--seed", a->seed, "Seed of the first episode (episode i uses seed + i)")
      ->capture_default_str();
  cmd->add_option("--length-m", a->length_m, "Override the episode length [m]");
  cmd->add_option("--traffic", a->traffic, "Override the number of traffic vehicles");
  cmd->add_flag("--recovery", a->recovery,
                "Also render recovery views (shifted +-0.6 m, rotated +-6 deg) every 4th step");
  cmd->callback([a] { run_collect(*a); });
}

}  // namespace alvinn::tools
