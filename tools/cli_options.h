#pragma once
// The command-line options that several subcommands share, each declared once here: its
// name, its help, its default shown, its range. A range comes from where the value is
// declared already (a scenario key for --traffic and --length-m, the DAgger config's keys
// for training options, the workers' limit), so each is written once; a value outside it
// is refused by the parser with the option named and the range said. A subcommand adds the
// options it takes; where the same name means something else per subcommand (--out is a
// folder, a file or a prefix), the subcommand passes its own help.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "common/config_keys.h"
#include "drive/world/scenario.h"

namespace alvinn::tools {

// A CLI11 check that a number lies in `range` ("must be in 0..2000"); NaN never does.
CLI::Validator in_range(const Range& range);

// How many episodes one command may run (drive, collect).
inline const Range kEpisodeCountRange = Range::integers(1, 100000);

// --scenario NAME|FILE[:lane=N]: a built-in scenario, a generated one (grid:SEED, ...) or
// a scenario TOML file.
void add_scenario_option(CLI::App* cmd, std::string& scenario);
// What to drive on: --scenario, or any network a user brings, --net (a .net.xml or a
// .sumocfg) or --osm (an OpenStreetMap extract, imported as `alvinn net --osm` does).
struct NetworkChoice {
  std::string net;
  std::string osm;
};
// --net FILE and --osm FILE.osm, each excluding the other.
void add_network_options(CLI::App* cmd, NetworkChoice& choice);
// The scenario to drive, converted into `work_dir`: --scenario's unless --net or --osm is
// given, then that network with an automatic route, `traffic` vehicles (30 when -1) and
// `seed`. Throws alvinn::Error naming the file for a bad scenario or network.
drive::Scenario prepare_chosen_scenario(const std::string& scenario, const NetworkChoice& choice,
                                        int traffic, std::uint64_t seed,
                                        const std::string& work_dir);


// The ego's route from the command line, in place of the scenario's own.
struct RouteArgs {
  std::vector<std::string> route;  // --route E1,E2,...: these edges, in order
  std::string from, to;            // --from EDGE [--to EDGE]: start there (and drive there)
};
// --route, --from and --to (--route excludes the other two; --to needs --from).
void add_route_options(CLI::App* cmd, RouteArgs& args);
// Puts the route options given into `scenario` (none given: unchanged). The edges are
// checked against the network when the episode starts (drive::plan_ego_route), with one
// error naming the scenario's file.
void apply_route_options(const RouteArgs& args, drive::Scenario& scenario);
// --policy expert|MODEL.alv|MODEL.onnx: who drives.
void add_policy_option(CLI::App* cmd, std::string& policy);
// --episodes N, in kEpisodeCountRange.
void add_episodes_option(CLI::App* cmd, int& episodes);
// --seed S: the seed of the (first) episode, or `help` for another meaning.
void add_seed_option(
    CLI::App* cmd, std::uint64_t& seed,
    const std::string& help = "Seed of the first episode (episode i uses seed + i)");
// --workers W: worker processes running episodes in parallel (drive::kWorkerRange).
void add_workers_option(CLI::App* cmd, int& workers);
// --traffic N: overrides the scenario's number of traffic vehicles (the range of the
// scenario key traffic.vehicles); `traffic` keeps -1 when not given.
void add_traffic_option(CLI::App* cmd, int& traffic);
// --length-m M: overrides the episode length [m] (the range of episode.length_m); -1 when
// not given.
void add_length_option(CLI::App* cmd, double& length_m);
// --out PATH with this subcommand's meaning; `required` makes CLI11 insist on it; `names`
// may add a short name ("-o,--out").
void add_out_option(CLI::App* cmd, std::string& out, const std::string& help, bool required,
                    const std::string& names = "--out");
// --quiet with this subcommand's meaning.
void add_quiet_flag(CLI::App* cmd, bool& quiet, const std::string& help);
// --force: allow replacing an earlier run of the same kind in the output folder, whole.
void add_force_flag(CLI::App* cmd, bool& force, const std::string& help);
// --recovery: the recovery views (render them, or train on them: `help` says which).
void add_recovery_flag(CLI::App* cmd, bool& recovery, const std::string& help);
// --suite NAME|FILE: a built-in benchmark suite or a suite JSON file.
void add_suite_option(CLI::App* cmd, std::string& suite, const std::string& help);
// --scale K: an enlargement of the 30x32 camera view (nearest neighbour), in 1..max.
void add_scale_option(CLI::App* cmd, int& scale, int max);

}  // namespace alvinn::tools
