#include "drive/episodes/rollout.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <utility>

#include "common/error.h"
#include "common/hash.h"
#include "common/text_file.h"
#include "datasets/episode_file.h"
#include "datasets/manifest.h"
#include "drive/episodes/ranked_workers.h"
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
  // Labels in other than the default bins are another recording (absent for the default,
  // so the plans of earlier runs stay what they were).
  if (e.label_bins && !(*e.label_bins == BinLayout{})) {
    nlohmann::json with = plan;
    with["bins"] = {{"count", e.label_bins->count},
                    {"kappa_max_per_m", e.label_bins->kappa_max_per_m},
                    {"sigma_bins", e.label_bins->sigma_bins},
                    {"warp_knee_per_m", e.label_bins->warp_knee_per_m}};
    return with.dump();
  }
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
// (the names a killed run with the same start would have used), passing over names taken on
// disk: a file there that this run does not adopt is not its to replace.
void name_entries(std::vector<PlannedEpisode>& plan, const datasets::Manifest& m,
                  const fs::path& dir) {
  long next = 0;
  for (const auto& e : m.episodes) next = std::max(next, episode_index(e.file) + 1);
  for (auto& p : plan) {
    if (!p.file.empty()) continue;
    std::error_code ec;
    do {
      char name[32];
      std::snprintf(name, sizeof name, "episode_%06ld.h5", next++);
      p.file = name;
    } while (fs::exists(fs::symlink_status(dir / p.file, ec)));
  }
}

// The complete episode files in `dir` that the manifest does not count (a run killed before
// counting them), by their plan; files that are not episodes of ours are left out.
std::vector<std::pair<std::string, std::string>> uncounted_by_plan(const fs::path& dir,
                                                                   const datasets::Manifest& m) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& name : datasets::scan_episode_files(dir)) {
    if (m.find(name) >= 0) continue;
    try {
      out.emplace_back(datasets::read_episode_header(dir / name).plan, name);
    } catch (const Error&) {
    }
  }
  return out;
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
  // A complete file a killed run wrote but had not counted is adopted, under whatever name,
  // when its plan is one wanted; any other file is never deleted or replaced.
  std::vector<PlannedEpisode> todo;
  std::vector<std::string> todo_plans;
  int adopted = 0;
  const auto leftovers = uncounted_by_plan(dir, writer.manifest());
  std::vector<PlannedEpisode> fresh;
  std::vector<std::string> fresh_plans;
  for (std::size_t i = 0; i < wanted.size(); ++i) {
    const auto left = std::find_if(leftovers.begin(), leftovers.end(),
                                   [&](const auto& l) { return l.first == plans[i]; });
    if (left != leftovers.end()) {
      writer.adopt(left->second);
      ++adopted;
      continue;
    }
    fresh.push_back(wanted[i]);
    fresh_plans.push_back(plans[i]);
  }
  name_entries(fresh, writer.manifest(), dir);
  for (std::size_t i = 0; i < fresh.size(); ++i) {
    const PlannedEpisode& p = fresh[i];
    const fs::path file = dir / p.file;
    if (const long at = writer.manifest().find(p.file); at >= 0) {
      // Counted before plans were recorded (older datasets): trust it as before.
      if (writer.manifest().episodes[static_cast<std::size_t>(at)].plan.empty()) continue;
      throw Error(file.string(),
                  "is counted in the manifest for another plan than this run's; "
                  "record into another folder");
    }
    std::error_code ec;
    if (fs::exists(fs::symlink_status(file, ec))) {
      // Only a name the caller chose can be taken here (name_entries passes over the rest).
      std::string what = "is not an episode file this run can use";
      try {
        const datasets::EpisodeHeader h = datasets::read_episode_header(file);
        what = "is an episode of another plan (" + h.scenario + ", seed " + std::to_string(h.seed) +
               ") that the manifest does not count";
      } catch (const Error& e) {
        what += std::string(" (") + e.what() + ")";
      }
      throw Error(file.string(), what +
                                     "; it is in the way of a planned episode and is left "
                                     "as it is: move it away");
    }
    todo.push_back(p);
    todo_plans.push_back(fresh_plans[i]);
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
    const EpisodeFilesFn files_of = [&](int index) {
      return std::vector<fs::path>{dir / todo[static_cast<std::size_t>(index)].file};
    };
    std::vector<EpisodeHint> hints;  // for the ranks' queue: longest expected first
    for (const auto& p : todo) hints.push_back(hint_of(make_job(p).episode));
    const auto outcomes = run_across_ranks(seeds, workers, fn, progress, files_of, hints);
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
