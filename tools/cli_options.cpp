#include "tools/cli_options.h"

#include <cstdlib>

#include "drive/episodes/workers.h"
#include "drive/world/network_build.h"
#include "drive/world/scenario.h"

namespace alvinn::tools {

CLI::Validator in_range(const Range& range) {
  return CLI::Validator(
      [range](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || end == nullptr || *end != '\0') return "'" + text + "' is not a number";
        if (!range.contains(v))
          return "'" + text + "' is out of range: it must be " + range.describe();
        return "";
      },
      range.describe());
}

void add_scenario_option(CLI::App* cmd, std::string& scenario) {
  cmd->add_option("--scenario", scenario,
                  "Built-in scenario name (see `alvinn scenarios`), a generated one (grid:SEED, "
                  "spider:SEED, random:SEED, e.g. grid:7:lanes=3:signals=0) or a scenario TOML "
                  "file, optionally NAME:lane=N")
      ->capture_default_str();
}

void add_network_options(CLI::App* cmd, NetworkChoice& choice) {
  CLI::Option* net = cmd->add_option(
      "--net", choice.net,
      "Drive any SUMO network instead: a .net.xml or a .sumocfg (automatic long route, random "
      "traffic)");
  CLI::Option* osm = cmd->add_option(
      "--osm", choice.osm,
      "Drive an OpenStreetMap extract instead (imported with netconvert as `alvinn net --osm` "
      "does)");
  net->excludes(osm);
}

drive::Scenario prepare_chosen_scenario(const std::string& scenario, const NetworkChoice& choice,
                                        int traffic, std::uint64_t seed,
                                        const std::string& work_dir) {
  const int vehicles = traffic >= 0 ? traffic : 30;
  if (!choice.osm.empty()) {
    // An OpenStreetMap file whatever its name ends in.
    drive::Scenario s = drive::scenario_for_net(choice.osm, vehicles, seed);
    if (s.osm_file.empty()) {
      s.osm_file = s.net_file.empty() ? s.sumocfg_file : s.net_file;
      s.net_file.clear();
      s.sumocfg_file.clear();
    }
    s.fingerprint = drive::scenario_fingerprint(s);
    return drive::convert_network(s, work_dir + "/net_" + s.name);
  }
  if (!choice.net.empty()) {
    return drive::prepare_network_scenario(choice.net, vehicles, seed, work_dir);
  }
  return drive::prepare_scenario(scenario, work_dir);
}

void add_route_options(CLI::App* cmd, RouteArgs& args) {
  CLI::Option* route =
      cmd->add_option("--route", args.route,
                      "The ego's route: edge ids in driving order, comma-separated (e1,e2,...)")
          ->delimiter(',');
  CLI::Option* from = cmd->add_option(
      "--from", args.from, "The ego starts on this edge (and plans a long route from there)");
  CLI::Option* to = cmd->add_option(
      "--to", args.to, "With --from: drive the shortest route to this edge, and end there");
  route->excludes(from)->excludes(to);
  to->needs(from);
}

void apply_route_options(const RouteArgs& args, drive::Scenario& scenario) {
  if (!args.route.empty()) {
    scenario.ego_route = args.route;
    scenario.ego_loop = false;
    scenario.ego_start_edge.clear();
    scenario.ego_destination.clear();
  } else if (!args.from.empty()) {
    scenario.ego_route.clear();
    scenario.ego_loop = false;
    scenario.ego_start_edge = args.from;
    scenario.ego_destination = args.to;
  }
}

void add_policy_option(CLI::App* cmd, std::string& policy) {
  cmd->add_option("--policy", policy, "'expert', a model file (MODEL.alv) or an ONNX policy (MODEL.onnx, docs/ONNX.md)")
      ->capture_default_str();
}

void add_episodes_option(CLI::App* cmd, int& episodes) {
  cmd->add_option("--episodes", episodes, "Number of episodes")
      ->check(in_range(kEpisodeCountRange))
      ->capture_default_str();
}

void add_seed_option(CLI::App* cmd, std::uint64_t& seed, const std::string& help) {
  cmd->add_option("--seed", seed, help)->capture_default_str();
}

void add_workers_option(CLI::App* cmd, int& workers) {
  cmd->add_option("--workers", workers, "Worker processes running episodes in parallel")
      ->check(in_range(drive::kWorkerRange))
      ->capture_default_str();
}

void add_traffic_option(CLI::App* cmd, int& traffic) {
  cmd->add_option("--traffic", traffic, "Override the number of traffic vehicles")
      ->check(in_range(drive::scenario_key_range("traffic.vehicles")));
}

void add_length_option(CLI::App* cmd, double& length_m) {
  cmd->add_option("--length-m", length_m, "Override the episode length [m] (0 = no limit)")
      ->check(in_range(drive::scenario_key_range("episode.length_m")));
}

void add_out_option(CLI::App* cmd, std::string& out, const std::string& help, bool required,
                    const std::string& names) {
  CLI::Option* o = cmd->add_option(names, out, help);
  if (required) o->required();
}

void add_quiet_flag(CLI::App* cmd, bool& quiet, const std::string& help) {
  cmd->add_flag("--quiet", quiet, help);
}

void add_force_flag(CLI::App* cmd, bool& force, const std::string& help) {
  cmd->add_flag("--force", force, help);
}

void add_recovery_flag(CLI::App* cmd, bool& recovery, const std::string& help) {
  cmd->add_flag("--recovery", recovery, help);
}

void add_suite_option(CLI::App* cmd, std::string& suite, const std::string& help) {
  cmd->add_option("--suite", suite, help)->capture_default_str();
}

void add_scale_option(CLI::App* cmd, int& scale, int max) {
  cmd->add_option("--scale", scale, "Enlargement of the 30x32 camera view (nearest neighbour)")
      ->check(CLI::Range(1, max))
      ->capture_default_str();
}

}  // namespace alvinn::tools
