// `alvinn drive`: runs episodes of a policy on a scenario (or on any SUMO network with
// --net), headless, each episode in a worker process; prints progress and a summary table
// and writes DIR/stats.json, DIR/episode_NNN.csv and DIR/episode_NNN.fcd.xml; with --video,
// also the MP4 of each episode (datasets/video_export.h), written by its worker.

#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/output_files.h"
#include "common/text_file.h"
#include "datasets/video_export.h"
#include "drive/drivers/model_policy.h"
#include "drive/episodes/episode_factory.h"
#include "drive/episodes/stats.h"
#include "drive/episodes/workers.h"
#include "drive/world/scenario.h"
#include "tools/cli_options.h"
#include "tools/commands.h"
#include "tools/scratch_dir.h"

namespace fs = std::filesystem;

namespace alvinn::tools {
namespace {

struct DriveArgs {
  std::string scenario = drive::default_scenario_name();
  NetworkChoice network;
  std::string policy = "expert";
  int episodes = 1;
  std::uint64_t seed = 1;
  std::string out;
  int workers = 1;
  int traffic = -1;
  double length_m = -1;
  double stuck_s = -1;
  double noise_std = 0;
  int kill_episode = -1;
  bool quiet = false;
  bool force = false;
  std::string video;
  RouteArgs route;
};

// The video of episode `index`: PATH itself for a single episode, else PATH_NNN.ext.
fs::path video_path(const std::string& video, int index, int episodes) {
  const fs::path p(video);
  if (episodes == 1) return p;
  char suffix[16];
  std::snprintf(suffix, sizeof suffix, "_%03d", index);
  return p.parent_path() / (p.stem().string() + suffix + p.extension().string());
}

void print_table(const std::vector<drive::EpisodeOutcome>& outcomes) {
  // Autonomy beside route completion: a stuck or time-limited episode is charged its final
  // stationary time (docs/SCORING.md), so it never shows 100 %.
  std::printf("\n%4s %8s %8s %6s %8s %9s %7s %5s %5s %5s %5s %5s %5s %8s %8s %-10s\n", "ep",
              "seed", "km", "int", "int/km", "auton%", "route%", "coll", "dep", "red", "yield",
              "miss", "offrd", "mean|o|", "max|o|", "end");
  const auto row = [](const char* ep, const std::string& seed, const drive::EpisodeMetrics& m) {
    std::printf("%4s %8s %8.3f %6d %8.2f %9.2f %7.1f %5d %5d %5d %5d %5d %5d %8.3f %8.3f", ep,
                seed.c_str(), m.km(), m.interventions, m.interventions_per_km(), m.autonomy_pct(),
                100.0 * m.route_completion(), m.collisions, m.lane_departures, m.red_lights,
                m.yield_failures, m.missed_turns, m.off_road, m.mean_abs_offset_m(),
                m.max_abs_offset_m);
  };
  for (const auto& o : outcomes) {
    if (!o.ok) {
      std::printf("%4d %8llu  FAILED (%s)\n", o.index, static_cast<unsigned long long>(o.seed),
                  o.failures.empty() ? "" : o.failures.back().c_str());
      continue;
    }
    row(std::to_string(o.index).c_str(), std::to_string(o.seed), o.result.metrics);
    std::printf(" %-10s%s\n", o.result.end_reason.c_str(), o.attempts > 1 ? " (retried)" : "");
  }
  const auto a = drive::aggregate(outcomes);
  row("all", "", a);
  std::printf("\n");
  // Where on the planned path the interventions happened (junction window, lane change, ...).
  if (a.interventions > 0) {
    std::printf("interventions by place: %s\n", drive::intervention_places_text(a).c_str());
  }
  // Why the episodes that did not finish ended, and what they did wrong, in words.
  for (const auto& o : outcomes) {
    if (!o.ok) continue;
    if (!o.result.end_detail.empty())
      std::printf("episode %d ended %s: %s\n", o.index, o.result.end_reason.c_str(),
                  o.result.end_detail.c_str());
    const auto& inf = o.result.infractions;
    for (std::size_t i = 0; i < inf.size() && i < 5; ++i)
      std::printf("episode %d: %s\n", o.index, inf[i].c_str());
    if (inf.size() > 5)
      std::printf("episode %d: ... %zu more in stats.json\n", o.index, inf.size() - 5);
  }
}

void run_drive(const DriveArgs& args) {
  if (args.out.empty()) throw Error("alvinn drive", "--out: an output folder is required");
  // Fail early on a bad policy (or a model no camera can feed), before any work.
  const bool expert = args.policy == "expert";
  if (!expert) {
    if (!fs::exists(args.policy)) throw Error(args.policy, "no such model file (and not 'expert')");
    drive::load_model_policy(args.policy);
  }
  // Every output before any driving: the run folder (new, empty, or with --force an earlier
  // drive run, replaced whole when this one is done) and the videos.
  StagedFolder out(args.out, drive::kDriveRunFolder, args.force, "--force");
  for (int i = 0; !args.video.empty() && i < args.episodes; ++i) {
    if (claim_output_file(video_path(args.video, i, args.episodes), kVideoFileKind) &&
        !args.quiet) {
      std::fprintf(stderr, "replacing the video %s\n",
                   video_path(args.video, i, args.episodes).c_str());
    }
  }

  ScratchDir work("drive");
  drive::Scenario scenario =
      prepare_chosen_scenario(args.scenario, args.network, args.traffic, args.seed, work.path());
  apply_route_options(args.route, scenario);

  std::vector<std::uint64_t> seeds;
  for (int i = 0; i < args.episodes; ++i)
    seeds.push_back(args.seed + static_cast<std::uint64_t>(i));

  const drive::EpisodeFn fn = [&](int index, std::uint64_t seed, int attempt) {
    drive::EpisodeSpec spec;
    spec.scenario = &scenario;
    spec.seed = seed;
    spec.driver = {expert ? "" : args.policy, 0.0};
    spec.keep_trajectory = true;
    spec.noise_std_per_m = args.noise_std;
    spec.length_m = args.length_m;
    spec.traffic = args.traffic;
    spec.stuck_s = args.stuck_s;
    spec.record = !args.video.empty();  // a video shows what the camera saw, the expert's too
    if (index == args.kill_episode && attempt == 0) {
      // Fault injection for tests: this worker dies mid-episode as if SUMO had aborted it.
      spec.observer = [](const drive::StepRecord& r) {
        if (r.step == 30) raise(SIGKILL);
      };
    }
    drive::EpisodeSetup setup(std::move(spec));
    drive::EpisodeResult result = setup.run();
    if (!args.video.empty()) {
      datasets::export_video(setup.recording(), video_path(args.video, index, args.episodes), {});
    }
    return result;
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

  // The run's files go into the staging folder, which replaces the output folder whole: a
  // reader sees this run or the one before, never a mix (and a full disk loses nothing).
  bool all_ok = true;
  for (const auto& o : outcomes) {
    all_ok = all_ok && o.ok;
    if (!o.ok) continue;
    char name[32];
    std::snprintf(name, sizeof name, "episode_%03d", o.index);
    drive::write_trajectory_csv(o.result.trajectory, (out.path() / name).string() + ".csv");
    drive::write_trajectory_fcd(o.result.trajectory, drive::VehicleParams{}.front_offset_m(),
                                (out.path() / name).string() + ".fcd.xml");
  }
  // The network the run drove on, so that the FCD files open in sumo-gui next to it.
  if (!scenario.net_file.empty())
    copy_file_atomically(scenario.net_file, out.path() / "network.net.xml");
  write_file_atomically(
      out.path() / "stats.json",
      drive::run_stats_json(scenario.name, args.policy, args.seed, args.workers, outcomes));
  out.commit();
  if (!args.quiet && out.replaces())
    std::fprintf(stderr, "replaced the earlier run in %s\n", args.out.c_str());
  if (!args.quiet) print_table(outcomes);
  if (!args.quiet && !args.video.empty()) {
    for (const auto& o : outcomes)
      if (o.ok) std::printf("video: %s\n", video_path(args.video, o.index, args.episodes).c_str());
  }
  if (!all_ok) exit_code() = 1;
}

}  // namespace

void register_drive(CLI::App& app) {
  auto args = std::make_shared<DriveArgs>();
  CLI::App* cmd = app.add_subcommand(
      "drive", "Drive episodes of a policy in SUMO traffic (headless) and report PilotNet metrics");
  add_scenario_option(cmd, args->scenario);
  add_network_options(cmd, args->network);
  add_route_options(cmd, args->route);
  add_policy_option(cmd, args->policy);
  add_episodes_option(cmd, args->episodes);
  add_seed_option(cmd, args->seed);
  add_out_option(cmd, args->out, "Output folder (stats.json, trajectories)", true);
  add_workers_option(cmd, args->workers);
  add_traffic_option(cmd, args->traffic);
  add_length_option(cmd, args->length_m);
  cmd->add_option("--stuck-s", args->stuck_s,
                  "End an episode as 'stuck' when the ego has not moved for this many seconds "
                  "(default: the scenario's episode.stuck_s, 60; 0 = never)")
      ->check(in_range(Range::closed(0, 1e6)));
  add_quiet_flag(cmd, args->quiet, "No progress or table");
  add_force_flag(cmd, args->force, "Replace an earlier drive run in --out (whole)");
  cmd->add_option("--video", args->video,
                  "Also write each episode's video (H.264 MP4, `alvinn video` layout) to this "
                  "file (several episodes: FILE_NNN.mp4)");
  // Diagnostics, hidden from --help: steering noise and a worker that dies mid-episode.
  cmd->add_option("--noise-std", args->noise_std, "")
      ->check(in_range(Range::closed(0, 1)))
      ->group("");
  cmd->add_option("--debug-kill-episode", args->kill_episode, "")->group("");
  cmd->callback([args]() { run_drive(*args); });
}

}  // namespace alvinn::tools
