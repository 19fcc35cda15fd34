#include "drive/suites/suite_run.h"

#include <filesystem>

#include "common/error.h"
#include "drive/camera/camera_source.h"
#include "drive/episodes/run_episode.h"
#include "drive/world/subprocess.h"
#include "render/appearance.h"

namespace fs = std::filesystem;

namespace alvinn::drive {
namespace {

// A netgenerate network for a generated condition, written to `dir`.
std::string generate_network(const SuiteCondition& c, const std::string& dir) {
  fs::create_directories(dir);
  const std::string out = (fs::path(dir) / "generated.net.xml").string();
  const std::string log = (fs::path(dir) / "netgenerate.log").string();
  std::vector<std::string> argv = {
      "netgenerate",   "--seed", std::to_string(c.net_seed), "--no-turnarounds", "true",
      "--no-warnings", "true"};
  if (c.generator == "grid") {
    argv.insert(argv.end(), {"--grid", "--grid.number", "4", "--grid.length", "200"});
  } else {
    // A random network with long edges and gentle geometry, big enough for long routes.
    argv.insert(argv.end(), {"--rand", "--rand.iterations", "60", "--rand.min-distance", "150",
                             "--rand.max-distance", "300", "--rand.min-angle", "60",
                             "--default.lanenumber", "1"});
  }
  argv.insert(argv.end(), {"-o", out});
  fs::remove(log);
  const int rc = run_command(argv, log);
  if (rc != 0 || !fs::is_regular_file(out)) {
    throw Error(c.id,
                "netgenerate failed (exit " + std::to_string(rc) + "): " + tail_of_file(log, 4));
  }
  return out;
}

}  // namespace

std::vector<Scenario> prepare_suite(const Suite& suite, const std::string& work_dir) {
  std::vector<Scenario> out;
  for (std::size_t i = 0; i < suite.conditions.size(); ++i) {
    const SuiteCondition& c = suite.conditions[i];
    const std::string dir = (fs::path(work_dir) / ("condition_" + std::to_string(i))).string();
    Scenario s;
    if (c.kind == NetworkKind::kBuiltin) {
      s = materialize_builtin(c.scenario, dir);
    } else {
      s = scenario_for_net(generate_network(c, dir), c.traffic_vehicles, c.net_seed);
      s.name = "generated-" + c.generator;
    }
    s.traffic_vehicles = c.traffic_vehicles;
    s.length_m = c.length_m;
    s.length_s = 0;
    out.push_back(build_network(s, (fs::path(dir) / "net").string()));
  }
  return out;
}

std::vector<EpisodeOutcome> run_suite(const Suite& suite, const std::vector<Scenario>& scenarios,
                                      const SuiteRunOptions& options) {
  if (!options.make_policy) throw Error("bench", "no policy factory");
  if (scenarios.size() != suite.conditions.size()) {
    throw Error(suite.full_name(), "prepared scenarios do not match the suite's conditions");
  }
  const std::vector<SuiteEpisode> episodes = suite_episodes(suite);
  std::vector<std::uint64_t> seeds;
  for (const auto& e : episodes) seeds.push_back(e.seed);

  const EpisodeFn fn = [&](int index, std::uint64_t seed, int /*attempt*/) {
    const SuiteEpisode& e = episodes.at(static_cast<std::size_t>(index));
    const SuiteCondition& c = suite.conditions[static_cast<std::size_t>(e.condition)];
    auto policy = options.make_policy();
    std::unique_ptr<CameraSource> camera;
    if (options.needs_camera) {
      render::AppearanceRandomisation ranges;
      ranges.enabled = c.appearance_randomised;
      // The appearance depends on the episode seed only, so every policy sees the same look.
      camera = std::make_unique<CameraSource>(options.camera, SceneOptions{},
                                              render::sample_appearance(ranges, seed));
    }
    EpisodeOptions opt;
    opt.seed = seed;
    opt.camera = camera.get();
    opt.length_m = c.length_m;
    opt.length_s = 0;
    opt.traffic_vehicles = c.traffic_vehicles;
    return run_episode(scenarios[static_cast<std::size_t>(e.condition)], *policy, opt);
  };
  return run_in_workers(seeds, options.workers, fn, options.progress);
}

}  // namespace alvinn::drive
