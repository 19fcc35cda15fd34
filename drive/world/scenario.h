#pragma once
// Scenarios: TOML files naming standard SUMO inputs, the traffic, the ego's route and the
// episode settings; the built-in ones ship inside the program. See drive/scenarios/*.toml.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/config_keys.h"
#include "drive/world/planner_params.h"

namespace alvinn::drive {

// Most traffic vehicles a scenario (or an option overriding it) may ask for: beyond it SUMO
// only fills memory (10^9 grew ~75 MB/s and never started).
inline constexpr int kMaxTrafficVehicles = 2000;

// One validated scenario. File paths are absolute (resolved against the TOML's folder).
struct Scenario {
  std::string name;
  std::string description;
  std::string source_file;  // the TOML file it came from ("" when made in code)
  // Hash of the files it was made from (its TOML and every input file it names), set by
  // prepare_scenario: two scenarios of one name and fingerprint drive the same roads.
  std::string fingerprint;

  // Network: exactly one of net_file, (nodes_file + edges_file), sumocfg_file, osm_file
  // (an OpenStreetMap extract, imported with netconvert: network_build.h).
  std::string net_file;
  std::string nodes_file, edges_file;
  std::string sumocfg_file;
  std::string osm_file;

  std::vector<std::string> route_files;  // extra SUMO route/flow files (optional)
  int traffic_vehicles = 0;              // vehicles generated on random routes, kept constant

  // Ego route: a list of edges (optionally looped), or a start edge and "keep driving" (or
  // a destination), or neither: a long route is planned (drive/world/route_planner.h).
  std::vector<std::string> ego_route;
  bool ego_loop = false;
  std::string ego_start_edge;
  // With ego_start_edge: drive the shortest route from there to this edge, and end there.
  std::string ego_destination;
  int ego_lane = 0;  // lane index among the edge's lanes open to the ego, 0 = rightmost
  // The ego's SUMO vehicle class ("passenger", "bus", "vip", ...); "" = automatic: a
  // passenger car, or the network's only class when no lane allows passenger cars
  // (World::ego_vclass() says which it became).
  std::string ego_vclass;
  double target_speed_mps = 13.0;  // [m/s]

  double control_hz = 10;  // [Hz] control (and SUMO step) rate
  double length_m = 2000;  // [m] episode ends after this distance (0 = no limit)
  double length_s = 0;     // [s] or after this time (0 = no limit)
  double stuck_s = 60;     // [s] an ego that has not moved this long ends `stuck` (0 = never)

  double max_offset_m = 1.0;           // [m] intervention when |lateral offset| exceeds this
  bool collision_intervention = true;  // a collision is an intervention too
  PlannerParams planner;               // the scripted speed controller ([planner])
  std::uint64_t seed = 1;
};

// The range of a scenario key ("traffic.vehicles", "episode.length_m") as the key table
// declares it, for the options that override that key (--traffic, --length-m). An unknown
// key is a bug (ALVINN_CHECK).
const Range& scenario_key_range(std::string_view key);

// Parses and validates scenario TOML `text`; relative paths resolve against `base_dir`;
// `file` names the source in errors. Throws alvinn::Error listing every problem at once.
Scenario parse_scenario(std::string_view text, const std::string& file,
                        const std::string& base_dir);

// The scenario as TOML that parse_scenario reads back to the same scenario: its files as the
// absolute paths they resolved to, numbers in their shortest round-trip form.
std::string scenario_to_toml(const Scenario& s);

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

// The SUMO vehicle classes a scenario may name (SUMO 1.15's list), for ego.vclass.
const std::vector<std::string>& sumo_vehicle_classes();

// A scenario that drives an existing SUMO network: an automatic long route, `vehicles` of
// traffic, default settings otherwise. The file's kind comes from its name: FILE.sumocfg is
// a SUMO configuration, FILE.osm (or .osm.xml) an OpenStreetMap extract, anything else a
// .net.xml; the scenario's name is the file's name without that suffix. Throws
// alvinn::Error if the file does not exist.
Scenario scenario_for_net(const std::string& net_file, int vehicles, std::uint64_t seed);

// The fingerprint of a scenario as read (before its network is converted): FNV-1a 64 over
// its TOML file's bytes and those of every input file it names, 16 hex digits. Throws
// alvinn::Error naming a file that cannot be read.
std::string scenario_fingerprint(const Scenario& s);

// A scenario as configs and the command line name it: "NAME" (the scenario's own ego lane)
// or "NAME:lane=N" (the ego drives lane N, 0 = the rightmost).
struct ScenarioChoice {
  std::string scenario;  // built-in name or TOML file
  int lane = -1;         // -1 = the scenario's own; -2 = malformed suffix
};

// Splits "NAME[:lane=N]" (never throws; see lane = -2).
ScenarioChoice parse_scenario_choice(const std::string& spec);

// The scenario `choice` ("NAME[:lane=N]", a built-in or a TOML file) ready to drive: its
// files under WORK/src, its network converted (convert_network) into WORK/net_NAME; with a
// lane, the ego drives that lane and the name says so ("oval-lane1"). Needs no libsumo
// (safe before fork). Throws alvinn::Error for an unknown scenario, a bad file, a malformed
// lane or a network netconvert refuses.
Scenario prepare_scenario(const std::string& choice, const std::string& work_dir);

// A SUMO network ready to drive: scenario_for_net (an automatic route, `vehicles` of
// traffic) with the network converted into WORK/net_NAME. Throws alvinn::Error like above.
Scenario prepare_network_scenario(const std::string& net_file, int vehicles, std::uint64_t seed,
                                  const std::string& work_dir);

}  // namespace alvinn::drive
