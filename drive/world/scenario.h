#pragma once
// Scenarios: TOML files naming standard SUMO inputs, the traffic, the ego's route and the
// episode settings; the built-in ones ship inside the program. See drive/scenarios/*.toml.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace alvinn::drive {

// One validated scenario. File paths are absolute (resolved against the TOML's folder).
struct Scenario {
  std::string name;
  std::string description;
  std::string source_file;  // the TOML file it came from ("" when made in code)

  // Network: exactly one of net_file, (nodes_file + edges_file), sumocfg_file.
  std::string net_file;
  std::string nodes_file, edges_file;
  std::string sumocfg_file;

  std::vector<std::string> route_files;  // extra SUMO route/flow files (optional)
  int traffic_vehicles = 0;              // vehicles generated on random routes, kept constant

  // Ego route: a list of edges (optionally looped), or a start edge and "keep driving",
  // or neither: a long route is picked automatically.
  std::vector<std::string> ego_route;
  bool ego_loop = false;
  std::string ego_start_edge;
  int ego_lane = 0;                // lane index on each route edge, 0 = rightmost
  double target_speed_mps = 13.0;  // [m/s]

  double control_hz = 10;  // [Hz] control (and SUMO step) rate
  double length_m = 2000;  // [m] episode ends after this distance (0 = no limit)
  double length_s = 0;     // [s] or after this time (0 = no limit)

  double max_offset_m = 1.0;           // [m] intervention when |lateral offset| exceeds this
  bool collision_intervention = true;  // a collision is an intervention too
  std::uint64_t seed = 1;
};

// Parses and validates scenario TOML `text`; relative paths resolve against `base_dir`;
// `file` names the source in errors. Throws alvinn::Error listing every problem at once.
Scenario parse_scenario(std::string_view text, const std::string& file,
                        const std::string& base_dir);

// Loads a scenario TOML file. Throws alvinn::Error (missing file, malformed TOML, bad
// values, missing referenced files).
Scenario load_scenario(const std::string& toml_path);

// A built-in scenario's name and one-line description.
struct BuiltinScenario {
  std::string name;
  std::string description;
};

// The scenarios shipped inside the program; the first is the default.
std::vector<BuiltinScenario> builtin_scenarios();
std::string default_scenario_name();

// Writes built-in scenario `name`'s files into `dir` (created if needed) and returns its
// loaded Scenario. Throws alvinn::Error for an unknown name.
Scenario materialize_builtin(const std::string& name, const std::string& dir);

// A built-in name, or a path to a TOML file. Built-ins are written into `work_dir`.
Scenario resolve_scenario(const std::string& name_or_file, const std::string& work_dir);

// A scenario that drives an existing SUMO network: an automatic long route, `vehicles` of
// traffic, default settings otherwise. Throws alvinn::Error if the file does not exist.
Scenario scenario_for_net(const std::string& net_file, int vehicles, std::uint64_t seed);

// Builds the scenario's network into `work_dir` with netconvert (plain XML, or a .net.xml
// rebuilt without junction-internal lanes, which avoids SUMO's looped-route assertion), and
// returns a copy whose net_file points at the result. Needs no libsumo (safe before fork).
// Throws alvinn::Error naming the input when netconvert refuses it.
Scenario build_network(const Scenario& scenario, const std::string& work_dir);

}  // namespace alvinn::drive
