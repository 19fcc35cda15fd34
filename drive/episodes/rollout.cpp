#include "drive/episodes/rollout.h"

#include <algorithm>
#include <cstdio>

#include "common/error.h"
#include "common/hash.h"
#include "common/text_file.h"
#include "datasets/episode_file.h"
#include "datasets/manifest.h"
#include "drive/episodes/workers.h"

namespace fs = std::filesystem;

namespace alvinn::drive {

EpisodeResult run_rollout(RolloutJob job, std::uint64_t seed) {
  job.episode.seed = seed;
  job.episode.record = !job.dataset_dir.empty();
  EpisodeSetup setup(std::move(job.episode));
  EpisodeResult result = setup.run();
  if (!job.dataset_dir.empty()) {
    datasets::write_episode_file(job.dataset_dir / job.file_name, setup.recording());
  }
  return result;
}

std::uint64_t episode_seed(std::uint64_t run_seed, const std::string& purpose, int iteration,
                           int scenario, int episode) {
  // FNV-1a over the purpose, then each field combined in and mixed (common/hash.h).
  std::uint64_t h = fnv1a64_text(purpose);
  auto mix = [&](std::uint64_t v) {
    h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    h = mix64(h);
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
  remove_stale_temporaries(dir);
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
