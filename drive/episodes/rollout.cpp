#include "drive/episodes/rollout.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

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
    datasets::Episode& e = setup.recording();
    e.plan = job.plan;
    datasets::write_episode_file(job.dataset_dir / job.file_name, e);
  }
  return result;
}

std::string episode_plan(const RolloutJob& job, std::uint64_t seed) {
  const EpisodeSpec& e = job.episode;
  ALVINN_CHECK(e.scenario != nullptr);
  const Scenario& s = *e.scenario;
  nlohmann::json recovery = nullptr;
  if (e.recovery) {
    recovery = {{"shift_m", e.recovery->shift_m},
                {"yaw_deg", e.recovery->yaw_deg},
                {"every_steps", e.recovery->every_steps}};
  }
  const bool expert = e.driver.model_file.empty();
  const nlohmann::json plan = {
      {"scenario", s.name},
      {"scenario_fingerprint", s.fingerprint},
      {"seed", seed},
      {"driver",
       expert ? std::string("expert") : "model " + hex64(file_fnv1a64(e.driver.model_file))},
      {"beta", expert ? 1.0 : e.driver.beta},
      {"length_m", e.length_m >= 0 ? e.length_m : s.length_m},
      {"length_s", e.length_s >= 0 ? e.length_s : s.length_s},
      {"traffic", e.traffic >= 0 ? e.traffic : s.traffic_vehicles},
      {"recovery", recovery},
      {"dagger_iteration", e.dagger_iteration}};
  return plan.dump();  // keys sorted: one text per plan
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

namespace {

// Index NNNNNN of "episode_NNNNNN.h5", or -1 for any other name.
long episode_index(const std::string& name) {
  if (name.size() != 17 || !name.starts_with("episode_") || !name.ends_with(".h5")) return -1;
  const std::string digits = name.substr(8, 6);
  if (digits.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stol(digits);
}

// Gives the unnamed entries of `plan` the names after the highest counted episode_NNNNNN.h5
// (the names a killed run with the same start would have used).
void name_entries(std::vector<PlannedEpisode>& plan, const datasets::Manifest& m) {
  long next = 0;
  for (const auto& e : m.episodes) next = std::max(next, episode_index(e.file) + 1);
  for (auto& p : plan) {
    if (!p.file.empty()) continue;
    char name[32];
    std::snprintf(name, sizeof name, "episode_%06ld.h5", next++);
    p.file = name;
  }
}

}  // namespace

void record_episodes(const fs::path& dir, const std::vector<PlannedEpisode>& plan, int workers,
                     const std::string& label,
                     const std::function<RolloutJob(const PlannedEpisode&)>& make_job) {
  datasets::DatasetWriter writer(dir);
  remove_stale_temporaries(dir);
  // What the manifest already counts, by plan: an episode recorded once needs no second copy.
  std::vector<std::string> counted_plans;
  for (const auto& e : writer.manifest().episodes) counted_plans.push_back(e.plan);
  std::vector<PlannedEpisode> wanted;
  std::vector<std::string> plans;
  for (const auto& p : plan) {
    const std::string key = episode_plan(make_job(p), p.seed);
    if (std::find(counted_plans.begin(), counted_plans.end(), key) != counted_plans.end()) continue;
    wanted.push_back(p);
    plans.push_back(key);
  }
  name_entries(wanted, writer.manifest());
  std::vector<PlannedEpisode> todo;
  std::vector<std::string> todo_plans;
  int adopted = 0;
  for (std::size_t i = 0; i < wanted.size(); ++i) {
    const PlannedEpisode& p = wanted[i];
    const fs::path file = dir / p.file;
    if (const long at = writer.manifest().find(p.file); at >= 0) {
      // Counted before plans were recorded (older datasets): trust it as before.
      if (writer.manifest().episodes[static_cast<std::size_t>(at)].plan.empty()) continue;
      throw Error(file.string(),
                  "is counted in the manifest for another plan than this run's; "
                  "record into another folder");
    }
    if (fs::exists(file)) {
      // A complete file (writes are atomic) of a run killed before it counted it: this run's
      // own only when it was recorded for the same plan.
      datasets::EpisodeHeader h;
      try {
        h = datasets::read_episode_header(file);
      } catch (const Error& e) {
        throw Error(file.string(), std::string("is in the way of a planned episode and is not an "
                                               "episode file this run can use (") +
                                       e.what() + "); move it away");
      }
      if (h.plan == plans[i]) {
        writer.adopt(p.file);
        ++adopted;
        continue;
      }
      std::fprintf(stderr,
                   "%s: discarding %s, left uncounted by an interrupted run of another plan "
                   "(%s, seed %llu); recording it anew\n",
                   label.c_str(), file.c_str(), h.scenario.c_str(),
                   static_cast<unsigned long long>(h.seed));
      fs::remove(file);
    }
    todo.push_back(p);
    todo_plans.push_back(plans[i]);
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
      RolloutJob job = make_job(todo[static_cast<std::size_t>(index)]);
      job.file_name = todo[static_cast<std::size_t>(index)].file;
      job.plan = todo_plans[static_cast<std::size_t>(index)];
      return run_rollout(std::move(job), seed);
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
