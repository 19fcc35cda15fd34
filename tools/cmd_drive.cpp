// `alvinn drive`: runs episodes of a policy on a scenario (or on any SUMO network with
// --net), headless, each episode in a worker process; prints progress and a summary table
// and writes DIR/stats.json, DIR/episode_NNN.csv and DIR/episode_NNN.fcd.xml.

#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/error.h"
#include "drive/episode.h"
#include "drive/camera_source.h"
#include "drive/expert.h"
#include "drive/model_camera.h"
#include "drive/net_policy.h"
#include "drive/scenario.h"
#include "drive/stats.h"
#include "drive/workers.h"
#include "nets/model.h"
#include "nets/model_file.h"
#include "tools/commands.h"
#include "tools/scratch_dir.h"

namespace fs = std::filesystem;

namespace alvinn::tools {
namespace {

struct DriveArgs {
  std::string scenario = drive::default_scenario_name();
  std::string net;
  std::string policy = "expert";
  int episodes = 1;
  std::uint64_t seed = 1;
  std::string out;
  int workers = 1;
  int traffic = -1;
  double length_m = -1;
  double noise_std = 0;
  int kill_episode = -1;
  bool quiet = false;
};

std::unique_ptr<drive::Policy> make_policy(const std::string& spec) {
  if (spec == "expert") return std::make_unique<drive::Expert>();
  if (!fs::exists(spec)) throw Error(spec, "no such model file (and not 'expert')");
  return std::make_unique<drive::NetPolicy>(spec);
}

void print_table(const std::vector<drive::EpisodeOutcome>& outcomes) {
  std::printf("\n%4s %8s %8s %6s %8s %9s %5s %5s %8s %8s %-10s\n", "ep", "seed", "km", "int",
              "int/km", "auton%", "coll", "dep", "mean|o|", "max|o|", "end");
  for (const auto& o : outcomes) {
    if (!o.ok) {
      std::printf("%4d %8llu  FAILED (%s)\n", o.index, static_cast<unsigned long long>(o.seed),
                  o.failures.empty() ? "" : o.failures.back().c_str());
      continue;
    }
    const auto& m = o.result.metrics;
    std::printf("%4d %8llu %8.3f %6d %8.2f %9.2f %5d %5d %8.3f %8.3f %-10s%s\n", o.index,
                static_cast<unsigned long long>(o.seed), m.km(), m.interventions,
                m.interventions_per_km(), m.autonomy_pct(), m.collisions, m.lane_departures,
                m.mean_abs_offset_m(), m.max_abs_offset_m, o.result.end_reason.c_str(),
                o.attempts > 1 ? " (retried)" : "");
  }
  const auto a = drive::aggregate(outcomes);
  std::printf("%4s %8s %8.3f %6d %8.2f %9.2f %5d %5d %8.3f %8.3f\n", "all", "", a.km(),
              a.interventions, a.interventions_per_km(), a.autonomy_pct(), a.collisions,
              a.lane_departures, a.mean_abs_offset_m(), a.max_abs_offset_m);
}

void run_drive(const DriveArgs& args) {
  if (args.episodes < 1) throw Error("--episodes", "must be at least 1");
  if (args.workers < 1) throw Error("--workers", "must be at least 1");
  if (args.out.empty()) throw Error("--out", "an output folder is required");
  // Fail early on a bad policy, before any work; a network drives from the camera.
  std::optional<render::CameraConfig> camera;
  if (args.policy != "expert") {
    if (!fs::exists(args.policy)) throw Error(args.policy, "no such model file (and not 'expert')");
    camera = drive::camera_for_model(nets::load_model(args.policy), args.policy);
  }

  ScratchDir work("drive");
  drive::Scenario scenario;
  if (!args.net.empty()) {
    scenario = drive::scenario_for_net(args.net, args.traffic >= 0 ? args.traffic : 30, args.seed);
  } else {
    scenario = drive::resolve_scenario(args.scenario, work.path());
  }
  scenario = drive::build_network(scenario, (fs::path(work.path()) / "net").string());

  std::vector<std::uint64_t> seeds;
  for (int i = 0; i < args.episodes; ++i)
    seeds.push_back(args.seed + static_cast<std::uint64_t>(i));

  const drive::EpisodeFn fn = [&](int index, std::uint64_t seed, int attempt) {
    auto policy = make_policy(args.policy);
    // One camera (and OSMesa context) per worker process, made after the fork.
    std::unique_ptr<drive::CameraSource> source;
    if (camera) source = std::make_unique<drive::CameraSource>(*camera);
    drive::EpisodeOptions opt;
    opt.seed = seed;
    opt.camera = source.get();
    opt.keep_trajectory = true;
    opt.noise_std_per_m = args.noise_std;
    opt.length_m = args.length_m;
    opt.traffic_vehicles = args.traffic;
    if (index == args.kill_episode && attempt == 0) {
      // Fault injection for tests: this worker dies mid-episode as if SUMO had aborted it.
      opt.observer = [](const drive::StepRecord& r) {
        if (r.step == 30) raise(SIGKILL);
      };
    }
    return drive::run_episode(scenario, *policy, opt);
  };
  const drive::ProgressFn progress = [&](const drive::EpisodeOutcome& o, int done, int total) {
    if (args.quiet) return;
    if (o.ok) {
      std::fprintf(stderr, "[%d/%d] episode %d: %.3f km, %d interventions, %d collisions%s\n", done,
                   total, o.index, o.result.metrics.km(), o.result.metrics.interventions,
                   o.result.metrics.collisions, o.attempts > 1 ? " (after a retry)" : "");
    } else {
      std::fprintf(stderr, "[%d/%d] episode %d FAILED: %s\n", done, total, o.index,
                   o.failures.empty() ? "" : o.failures.back().c_str());
    }
  };
  if (!args.quiet) {
    std::fprintf(stderr, "driving %s with %s: %d episode(s), %d worker(s)\n", scenario.name.c_str(),
                 args.policy.c_str(), args.episodes, args.workers);
  }
  const auto outcomes = drive::run_in_workers(seeds, args.workers, fn, progress);

  fs::create_directories(args.out);
  bool all_ok = true;
  for (const auto& o : outcomes) {
    all_ok = all_ok && o.ok;
    if (!o.ok) continue;
    char name[32];
    std::snprintf(name, sizeof name, "episode_%03d", o.index);
    drive::write_trajectory_csv(o.result.trajectory, (fs::path(args.out) / name).string() + ".csv");
    drive::write_trajectory_fcd(o.result.trajectory, drive::VehicleParams{}.front_offset_m(),
                                (fs::path(args.out) / name).string() + ".fcd.xml");
  }
  // The network the run drove on, so that the FCD files open in sumo-gui next to it.
  const fs::path net_copy = fs::path(args.out) / "network.net.xml";
  if (!scenario.net_file.empty()) {
    fs::copy_file(scenario.net_file, net_copy.string() + ".tmp",
                  fs::copy_options::overwrite_existing);
    fs::rename(net_copy.string() + ".tmp", net_copy);
  }
  drive::write_file_atomically(
      (fs::path(args.out) / "stats.json").string(),
      drive::run_stats_json(scenario.name, args.policy, args.seed, args.workers, outcomes));
  if (!args.quiet) print_table(outcomes);
  if (!all_ok) exit_code() = 1;
}

}  // namespace

void register_drive(CLI::App& app) {
  auto args = std::make_shared<DriveArgs>();
  CLI::App* cmd = app.add_subcommand(
      "drive", "Drive episodes of a policy in SUMO traffic (headless) and report PilotNet metrics");
  cmd->add_option("--scenario", args->scenario, "Built-in scenario name or scenario TOML file")
      ->capture_default_str();
  cmd->add_option("--net", args->net,
                  "Drive any SUMO .net.xml instead (automatic long route, random traffic)");
  cmd->add_option("--policy", args->policy, "'expert' or a model file")->capture_default_str();
  cmd->add_option("--episodes", args->episodes, "Number of episodes")->capture_default_str();
  cmd->add_option("--seed", args->seed, "Seed of the first episode (episode i uses seed + i)")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Output folder (stats.json, trajectories)")->required();
  cmd->add_option("--workers", args->workers, "Worker processes running episodes in parallel")
      ->capture_default_str();
  cmd->add_option("--traffic", args->traffic, "Override the number of traffic vehicles");
  cmd->add_option("--length-m", args->length_m, "Override the episode length [m]");
  cmd->add_flag("--quiet", args->quiet, "No progress or table");
  // Diagnostics, hidden from --help: steering noise and a worker that dies mid-episode.
  cmd->add_option("--noise-std", args->noise_std, "")->group("");
  cmd->add_option("--debug-kill-episode", args->kill_episode, "")->group("");
  cmd->callback([args]() { run_drive(*args); });
}

}  // namespace alvinn::tools
