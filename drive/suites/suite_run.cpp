#include "drive/suites/suite_run.h"

#include <filesystem>

#include "common/error.h"
#include "drive/camera/camera_source.h"
#include "drive/episodes/ranked_workers.h"
#include "drive/episodes/run_episode.h"
#include "drive/world/network_build.h"
#include "render/appearance.h"

namespace fs = std::filesystem;

namespace alvinn::drive {
std::vector<Scenario> prepare_suite(const Suite& suite, const std::string& work_dir) {
  std::vector<Scenario> out;
  for (std::size_t i = 0; i < suite.conditions.size(); ++i) {
    const SuiteCondition& c = suite.conditions[i];
    const std::string dir = (fs::path(work_dir) / ("condition_" + std::to_string(i))).string();
    Scenario s;
    if (c.kind == NetworkKind::kBuiltin) {
      s = prepare_scenario(c.scenario, dir);
    } else {
      s = prepare_network_scenario(generate_network(c.generator, c.net_seed, dir, c.id),
                                   c.traffic_vehicles, c.net_seed, dir);
      s.name = "generated-" + c.generator;
    }
    s.traffic_vehicles = c.traffic_vehicles;
    s.length_m = c.length_m;
    s.length_s = 0;
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<EpisodeOutcome> run_suite(const Suite& suite, const std::vector<Scenario>& scenarios,
                                      const SuiteRunOptions& options) {
  if (scenarios.size() != suite.conditions.size()) {
    throw Error(suite.full_name(), "prepared scenarios do not match the suite's conditions");
  }
  const std::vector<SuiteEpisode> episodes = suite_episodes(suite);
  std::vector<std::uint64_t> seeds;
  for (const auto& e : episodes) seeds.push_back(e.seed);

  const EpisodeFn fn = [&](int index, std::uint64_t seed, int /*attempt*/) {
    const SuiteEpisode& e = episodes.at(static_cast<std::size_t>(index));
    const SuiteCondition& c = suite.conditions[static_cast<std::size_t>(e.condition)];
    EpisodeSpec spec;
    spec.scenario = &scenarios[static_cast<std::size_t>(e.condition)];
    spec.seed = seed;
    spec.driver = options.driver;
    render::AppearanceRandomisation ranges;
    ranges.enabled = c.appearance_randomised;
    // The appearance depends on the episode seed only, so every policy sees the same look.
    spec.appearance = render::sample_appearance(ranges, seed);
    spec.length_m = c.length_m;
    spec.length_s = 0;
    spec.traffic = c.traffic_vehicles;
    spec.stuck_s = suite.stuck_s;  // v1: 0, never (as v1 always ran)
    return EpisodeSetup(std::move(spec)).run();
  };
  std::vector<EpisodeHint> hints;  // for the ranks' queue: longest expected first
  for (const auto& e : episodes) {
    const SuiteCondition& c = suite.conditions[static_cast<std::size_t>(e.condition)];
    EpisodeSpec spec;
    spec.scenario = &scenarios[static_cast<std::size_t>(e.condition)];
    spec.length_m = c.length_m;
    spec.traffic = c.traffic_vehicles;
    hints.push_back(hint_of(spec));
  }
  return run_across_ranks(seeds, options.workers, fn, options.progress, {}, hints);
}

}  // namespace alvinn::drive
