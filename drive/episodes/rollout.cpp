#include "drive/episodes/rollout.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "common/error.h"
#include "datasets/atomic_file.h"
#include "datasets/episode_file.h"
#include "datasets/manifest.h"
#include "drive/camera/camera_source.h"
#include "drive/episodes/episode_recorder.h"
#include "drive/drivers/expert.h"
#include "drive/drivers/net_policy.h"
#include "drive/episodes/workers.h"
#include "nets/model.h"

namespace fs = std::filesystem;

namespace alvinn::drive {

EpisodeResult run_rollout(const RolloutJob& job, std::uint64_t seed) {
  ALVINN_CHECK(job.scenario != nullptr);
  CameraSource camera;
  Expert expert;
  std::unique_ptr<NetPolicy> learner;
  std::unique_ptr<BetaMixture> mixture;
  Policy* driver = &expert;
  if (!job.model_file.empty()) {
    learner = std::make_unique<NetPolicy>(job.model_file);
    if (job.beta <= 0.0) {
      driver = learner.get();
    } else if (job.beta < 1.0) {
      mixture = std::make_unique<BetaMixture>(expert, *learner, job.beta, seed);
      driver = mixture.get();
    }
  }

  RecorderOptions ro;
  if (learner) ro.bins = learner->model().bins;
  // What `alvinn video` shows besides the frames: the road map, the traffic, the network's
  // output units (a few hundred kB per episode; training reads none of it).
  ro.keep_map = ro.keep_traffic = ro.keep_driver_output = true;
  if (job.recovery) {
    ro.camera = &camera;
    ro.shift_m = job.recovery->shift_m;
    for (double d : job.recovery->yaw_deg) ro.yaw_rad.push_back(d * M_PI / 180.0);
    ro.every_steps = job.recovery->every_steps;
  }
  EpisodeRecorder recorder(ro);

  EpisodeOptions opt;
  opt.seed = seed;
  opt.camera = &camera;
  opt.length_m = job.length_m;
  opt.traffic_vehicles = job.traffic;
  opt.keep_trajectory = job.keep_trajectory;
  const bool record = !job.dataset_dir.empty();
  if (record) opt.observer = recorder.observer();
  EpisodeResult result = run_episode(*job.scenario, *driver, opt);

  if (record) {
    datasets::Episode& e = recorder.episode();
    e.scenario = job.scenario->name;
    e.seed = seed;
    e.dagger_iteration = job.iteration;
    e.beta = job.model_file.empty() ? 1.0 : job.beta;
    e.control_rate_hz = job.scenario->control_hz;
    e.program_version = ALVINN_VERSION;
    const auto& c = camera.camera();
    char cam[256];
    std::snprintf(cam, sizeof cam,
                  "{\"rows\": %d, \"cols\": %d, \"height_m\": %g, \"pitch_down_deg\": %g, "
                  "\"hfov_deg\": %g, \"forward_m\": %g, \"supersample\": %d}",
                  c.rows, c.cols, c.height_m, c.pitch_down_deg, c.hfov_deg, c.forward_m,
                  c.supersample);
    e.camera_json = cam;
    datasets::write_episode_file(job.dataset_dir / job.file_name, e);
  }
  return result;
}

std::uint64_t episode_seed(std::uint64_t run_seed, const std::string& purpose, int iteration,
                           int scenario, int episode) {
  // FNV-1a over the purpose, then a splitmix64 finaliser over every field.
  std::uint64_t h = 1469598103934665603ull;
  for (char c : purpose) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  auto mix = [&](std::uint64_t v) {
    h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    std::uint64_t z = h;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    h = z ^ (z >> 31);
  };
  mix(run_seed);
  mix(static_cast<std::uint64_t>(iteration));
  mix(static_cast<std::uint64_t>(scenario));
  mix(static_cast<std::uint64_t>(episode));
  return 1 + h % 2147483646ull;
}

void record_episodes(const fs::path& dir, const std::vector<PlannedEpisode>& plan, int workers,
                     const std::string& label,
                     const std::function<RolloutJob(const PlannedEpisode&)>& make_job) {
  datasets::DatasetWriter writer(dir);
  datasets::remove_stale_temporaries(dir);
  std::vector<PlannedEpisode> todo;
  int adopted = 0;
  for (const auto& p : plan) {
    if (writer.manifest().find(p.file) >= 0) continue;
    if (fs::exists(dir / p.file)) {
      // Written completely (atomically) by a run that was killed before it counted it.
      try {
        writer.adopt(p.file);
        ++adopted;
        continue;
      } catch (const Error& e) {
        std::fprintf(stderr, "%s: re-recording %s (%s)\n", label.c_str(), p.file.c_str(), e.what());
        fs::remove(dir / p.file);
      }
    }
    todo.push_back(p);
  }
  const int done_before = static_cast<int>(plan.size() - todo.size());
  if (done_before > 0) {
    std::fprintf(stderr, "%s: %d of %zu episodes already recorded%s\n", label.c_str(), done_before,
                 plan.size(), adopted ? " (some adopted after an interruption)" : "");
  }
  if (!todo.empty()) {
    std::vector<std::uint64_t> seeds;
    for (const auto& p : todo) seeds.push_back(p.seed);
    const EpisodeFn fn = [&](int index, std::uint64_t seed, int /*attempt*/) {
      return run_rollout(make_job(todo[static_cast<std::size_t>(index)]), seed);
    };
    const ProgressFn progress = [&](const EpisodeOutcome& o, int done, int total) {
      const PlannedEpisode& p = todo[static_cast<std::size_t>(o.index)];
      if (!o.ok) {
        std::fprintf(stderr, "%s: episode %d/%d (%s) FAILED: %s\n", label.c_str(),
                     done_before + done, static_cast<int>(plan.size()), p.file.c_str(),
                     o.failures.empty() ? "" : o.failures.back().c_str());
        return;
      }
      writer.adopt(p.file);
      const auto& m = o.result.metrics;
      std::fprintf(stderr, "%s: episode %d/%d %s: %lld steps, %.2f km, %d interventions\n",
                   label.c_str(), done_before + done, static_cast<int>(plan.size()), p.file.c_str(),
                   static_cast<long long>(m.steps), m.km(), m.interventions);
      (void)total;
    };
    const auto outcomes = run_in_workers(seeds, workers, fn, progress);
    for (const auto& o : outcomes) {
      if (!o.ok) {
        throw Error((dir / todo[static_cast<std::size_t>(o.index)].file).string(),
                    "the episode failed twice: " + (o.failures.empty() ? "" : o.failures.back()));
      }
    }
  }
  // One order however the run was interrupted and whichever worker finished first.
  datasets::Manifest m = datasets::read_manifest(dir);
  std::sort(m.episodes.begin(), m.episodes.end(),
            [](const auto& a, const auto& b) { return a.file < b.file; });
  datasets::write_manifest(dir, m);
}

}  // namespace alvinn::drive
