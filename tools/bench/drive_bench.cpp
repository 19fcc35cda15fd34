// Closed-loop driving benchmark (docs/BENCHMARKS.md, drive section):
//  1. episodes in worker processes, 1 worker vs 2 workers (wall time, speed-up);
//  2. steps/s of one closed loop in this process: expert, built-in "boulevard" scenario with
//     50 traffic vehicles (libsumo step + traffic read + expert + speed planner + monitor),
//     no camera unless asked for.
// Usage: alvinn_drive_bench [episodes=4] [sim_seconds=300] [repetitions=5] [scenario=boulevard]
//                           [camera=0]
// SCENARIO is any name `alvinn drive --scenario` takes (town, grid:3, ...); camera=1 renders
// the default 30x32 camera every step, as a learner's closed loop does (issue 15's
// benchmark: `alvinn_drive_bench 4 300 5 town 1`).

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "drive/camera/camera_source.h"
#include "drive/episodes/run_episode.h"
#include "drive/drivers/expert.h"
#include "drive/world/network_build.h"
#include "drive/world/scenario.h"
#include "drive/episodes/workers.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace drive = alvinn::drive;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  const int episodes = argc > 1 ? std::atoi(argv[1]) : 4;
  const double sim_s = argc > 2 ? std::atof(argv[2]) : 300.0;
  const int repetitions = argc > 3 ? std::max(1, std::atoi(argv[3])) : 5;
  const std::string scenario = argc > 4 ? argv[4] : "boulevard";
  const bool camera = argc > 5 && std::atoi(argv[5]) != 0;
  const std::string work =
      (std::filesystem::temp_directory_path() / ("alvinn-drive-bench-" + std::to_string(getpid())))
          .string();
  try {
    drive::Scenario s;
    if (scenario == "boulevard") {
      s = drive::materialize_builtin("boulevard", work + "/b");
      s = drive::convert_network(s, work + "/net");
    } else {
      s = drive::prepare_scenario(scenario, work + "/s");
    }
    std::printf("scenario %s, 50 traffic vehicles, camera %s\n", scenario.c_str(),
                camera ? "on (30x32, rendered every step)" : "off");
    auto episode = [&](std::uint64_t seed, double seconds) {
      drive::Expert expert;
      drive::EpisodeOptions opt;
      // Made in the worker (after the fork): each process has its own OSMesa context.
      std::unique_ptr<drive::CameraSource> cam;
      if (camera) cam = std::make_unique<drive::CameraSource>();
      opt.camera = cam.get();
      opt.seed = seed;
      opt.length_m = 0;
      opt.length_s = seconds;
      opt.traffic_vehicles = 50;
      return drive::run_episode(s, expert, opt);
    };

    // 1. Workers (fork before this process touches libsumo).
    std::vector<std::uint64_t> seeds;
    for (int i = 0; i < episodes; ++i) seeds.push_back(100 + i);
    const drive::EpisodeFn fn = [&](int, std::uint64_t seed, int) {
      return episode(seed, sim_s / 2);
    };
    // Repetitions alternate 1 and 2 workers; best-of per configuration, since other load on a
    // shared machine only ever slows a run down (the median is printed too).
    std::vector<double> wall[2];
    std::int64_t steps = 0;
    for (int r = 0; r < repetitions; ++r) {
      for (int w = 1; w <= 2; ++w) {
        const auto t0 = Clock::now();
        const auto out = drive::run_in_workers(seeds, w, fn);
        wall[w - 1].push_back(seconds_since(t0));
        steps = 0;
        for (const auto& o : out) steps += o.result.metrics.steps;
      }
    }
    double best[2], median[2];
    for (int w = 0; w < 2; ++w) {
      std::sort(wall[w].begin(), wall[w].end());
      best[w] = wall[w].front();
      median[w] = wall[w][wall[w].size() / 2];
      std::printf(
          "workers=%d: %d episodes x %.0f s simulated, %lld steps, wall best %.2f s (%.0f steps/s "
          "total), median %.2f s, of %d runs\n",
          w + 1, episodes, sim_s / 2, static_cast<long long>(steps), best[w], steps / best[w],
          median[w], repetitions);
    }
    std::printf("speed-up 2 workers vs 1: %.2fx best-of, %.2fx median\n", best[0] / best[1],
                median[0] / median[1]);

    // 2. One closed loop in this process, timed over the loop only.
    Clock::time_point first, last;
    drive::Expert expert;
    drive::EpisodeOptions opt;
    std::unique_ptr<drive::CameraSource> cam;
    if (camera) cam = std::make_unique<drive::CameraSource>();
    opt.camera = cam.get();
    opt.seed = 1;
    opt.length_m = 0;
    opt.length_s = sim_s;
    opt.traffic_vehicles = 50;
    std::int64_t n = 0;
    opt.observer = [&](const drive::StepRecord& r) {
      if (r.step == 0) first = Clock::now();
      last = Clock::now();
      ++n;
    };
    const auto t0 = Clock::now();
    const auto res = drive::run_episode(s, expert, opt);
    const double total = seconds_since(t0);
    const double loop = std::chrono::duration<double>(last - first).count();
    std::printf(
        "closed loop, 1 process: %lld steps, %.1f traffic vehicles on average, "
        "%.0f steps/s (loop), %.2f s with SUMO start-up; %d interventions, %d collisions\n",
        static_cast<long long>(res.metrics.steps), res.metrics.mean_traffic_vehicles(),
        (n - 1) / loop, total, res.metrics.interventions, res.metrics.collisions);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "drive_bench: %s\n", e.what());
    std::filesystem::remove_all(work);
    return 1;
  }
  std::filesystem::remove_all(work);
  return 0;
}
