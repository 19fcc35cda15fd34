#include "drive/world/scenario.h"

#include <toml++/toml.h>

#include <algorithm>
#include <filesystem>

#include "common/config_keys.h"
#include "common/error.h"
#include "common/hash.h"
#include "common/names.h"
#include "common/problems.h"
#include "common/text_file.h"
#include "drive/world/embedded_scenarios.h"
#include "drive/world/generated_networks.h"
#include "drive/world/network_build.h"
#include "drive/world/toml_keys.h"

namespace fs = std::filesystem;

namespace alvinn::drive {
namespace {

// What a scenario file says, before paths are resolved and the network kind is checked.
struct ScenarioText {
  Scenario s;
  std::string net, nodes, edges, sumocfg, osm;
  std::vector<std::string> routes;
};

#define ALVINN_MEMBER(type, expr) \
  static_cast<type& (*)(ScenarioText&)>([](ScenarioText& t) -> type& { return expr; })

// Every key of a scenario file, declared once.
const ConfigKey<ScenarioText> kKeys[] = {
    {"", "name", ALVINN_MEMBER(std::string, t.s.name), Range::any(),
     "short name (default: the file's stem)"},
    {"", "description", ALVINN_MEMBER(std::string, t.s.description), Range::any(), "one line"},
    {"", "seed", ALVINN_MEMBER(std::uint64_t, t.s.seed), Range::closed(0, 9.0e15), "seed"},
    {"network", "net", ALVINN_MEMBER(std::string, t.net), Range::any(), "a SUMO .net.xml"},
    {"network", "nodes", ALVINN_MEMBER(std::string, t.nodes), Range::any(),
     "plain node XML (with edges), built with netconvert"},
    {"network", "edges", ALVINN_MEMBER(std::string, t.edges), Range::any(), "plain edge XML"},
    {"network", "sumocfg", ALVINN_MEMBER(std::string, t.sumocfg), Range::any(),
     "a SUMO configuration"},
    {"network", "osm", ALVINN_MEMBER(std::string, t.osm), Range::any(),
     "an OpenStreetMap extract (.osm), imported with netconvert"},
    {"traffic", "vehicles", ALVINN_MEMBER(int, t.s.traffic_vehicles),
     Range::integers(0, kMaxTrafficVehicles), "vehicles on random routes, kept constant"},
    {"traffic", "routes", ALVINN_MEMBER(std::vector<std::string>, t.routes), Range::any(),
     "extra SUMO route or flow files"},
    {"ego", "route", ALVINN_MEMBER(std::vector<std::string>, t.s.ego_route), Range::any(),
     "edge ids of the ego's route"},
    {"ego", "loop", ALVINN_MEMBER(bool, t.s.ego_loop), Range::any(), "repeat the route"},
    {"ego", "start_edge", ALVINN_MEMBER(std::string, t.s.ego_start_edge), Range::any(),
     "or: start here and keep driving"},
    {"ego", "destination", ALVINN_MEMBER(std::string, t.s.ego_destination), Range::any(),
     "with start_edge: drive the shortest route to this edge"},
    {"ego", "lane", ALVINN_MEMBER(int, t.s.ego_lane), Range::integers(0, 16),
     "lane index on each route edge, 0 = rightmost"},
    {"ego", "vclass", ALVINN_MEMBER(std::string, t.s.ego_vclass), Range::any(),
     "SUMO vehicle class (default: passenger, or the network's only class)"},
    {"ego", "target_speed_mps", ALVINN_MEMBER(double, t.s.target_speed_mps), Range::closed(1, 40),
     "[m/s]"},
    {"episode", "control_hz", ALVINN_MEMBER(double, t.s.control_hz), Range::closed(1, 100),
     "[Hz] control and SUMO step rate"},
    {"episode", "length_m", ALVINN_MEMBER(double, t.s.length_m), Range::closed(0, 1e6),
     "[m] episode length (0 = no limit)"},
    {"episode", "length_s", ALVINN_MEMBER(double, t.s.length_s), Range::closed(0, 1e6),
     "[s] episode duration (0 = no limit)"},
    {"episode", "stuck_s", ALVINN_MEMBER(double, t.s.stuck_s), Range::closed(0, 1e6),
     "[s] end the episode as `stuck` when the ego has not moved for this long (0 = never)"},
    {"intervention", "max_offset_m", ALVINN_MEMBER(double, t.s.max_offset_m),
     Range::closed(0.1, 10), "[m] intervention beyond this lateral offset"},
    {"intervention", "collision", ALVINN_MEMBER(bool, t.s.collision_intervention), Range::any(),
     "a collision is an intervention too"},
    {"planner", "lateral_accel_mps2", ALVINN_MEMBER(double, t.s.planner.lateral_accel_mps2),
     Range::closed(0.5, 10), "[m/s^2] curve speed limit: speed^2 * curvature <= this"},
    {"planner", "comfort_decel_mps2", ALVINN_MEMBER(double, t.s.planner.comfort_decel_mps2),
     Range::closed(0.5, 8), "[m/s^2] planned braking before curves, lower limits, stop lines"},
    {"planner", "stop_decel_mps2", ALVINN_MEMBER(double, t.s.planner.stop_decel_mps2),
     Range::closed(0.5, 8), "[m/s^2] stop at an amber light only if this braking is enough"},
    {"planner", "stop_margin_m", ALVINN_MEMBER(double, t.s.planner.stop_margin_m),
     Range::closed(0, 10), "[m] the front bumper stops this far before a stop line"},
    {"planner", "yield_gap_s", ALVINN_MEMBER(double, t.s.planner.yield_gap_s),
     Range::closed(0, 30), "[s] at a junction without priority, cross only this long before a "
     "foe with priority arrives"},
    {"planner", "lane_speed_limits", ALVINN_MEMBER(bool, t.s.planner.lane_speed_limits),
     Range::any(), "the lanes' speed limits cap ego.target_speed_mps"},
};
#undef ALVINN_MEMBER

std::string resolve_path(const std::string& base_dir, const std::string& p) {
  fs::path path(p);
  if (path.is_relative()) path = fs::path(base_dir) / path;
  return fs::absolute(path).lexically_normal().string();
}

void require_file(const std::string& path, const char* what, Problems& pr) {
  if (!fs::is_regular_file(path)) pr.add(std::string(what) + " '" + path + "' does not exist");
}

}  // namespace

const Range& scenario_key_range(std::string_view key) {
  for (const auto& k : kKeys)
    if (k.full_name() == key) return k.range;
  ALVINN_CHECK_MSG(false, "no such scenario key");
}

Scenario parse_scenario(std::string_view text, const std::string& file,
                        const std::string& base_dir) {
  const toml::table root = parse_toml(text, file);
  Problems pr;
  ScenarioText t;
  read_toml_keys<ScenarioText>(root, kKeys, t, pr);
  check_ranges<ScenarioText>(kKeys, t, pr);
  Scenario& s = t.s;
  s.source_file = file;
  const bool named = !s.name.empty();
  if (!named) s.name = fs::path(file).stem().string();
  // The name becomes paths (WORK/net_NAME/NAME.net.xml): it must stay one plain name.
  pr.need(is_plain_name(s.name),
          plain_name_message(s.name, named ? "name" : "the file's stem (the default name)") +
              (named ? "" : "; set name = \"...\""));

  if (root["network"].is_table()) {
    const int kinds = !t.net.empty() + (!t.nodes.empty() || !t.edges.empty()) + !t.sumocfg.empty() +
                      !t.osm.empty();
    if (kinds != 1) {
      pr.add("[network] needs exactly one of: net, nodes + edges, sumocfg, osm");
    } else if (!t.osm.empty()) {
      s.osm_file = resolve_path(base_dir, t.osm);
      require_file(s.osm_file, "network.osm", pr);
    } else if (!t.net.empty()) {
      s.net_file = resolve_path(base_dir, t.net);
      require_file(s.net_file, "network.net", pr);
    } else if (!t.sumocfg.empty()) {
      s.sumocfg_file = resolve_path(base_dir, t.sumocfg);
      require_file(s.sumocfg_file, "network.sumocfg", pr);
    } else if (t.nodes.empty() || t.edges.empty()) {
      pr.add("[network] nodes and edges go together");
    } else {
      s.nodes_file = resolve_path(base_dir, t.nodes);
      s.edges_file = resolve_path(base_dir, t.edges);
      require_file(s.nodes_file, "network.nodes", pr);
      require_file(s.edges_file, "network.edges", pr);
    }
  } else if (!root.contains("network")) {
    pr.add("missing [network] table");
  }
  for (const auto& r : t.routes) {
    s.route_files.push_back(resolve_path(base_dir, r));
    require_file(s.route_files.back(), "traffic.routes", pr);
  }
  if (const toml::array* r = root["ego"]["route"].as_array(); r && r->empty()) {
    pr.add("ego.route: expected a non-empty list of edge ids");
  }
  if (!s.ego_route.empty() && !s.ego_start_edge.empty()) {
    pr.add("ego: give either route or start_edge, not both");
  }
  if (!s.ego_vclass.empty()) {
    const auto& known = sumo_vehicle_classes();
    if (std::find(known.begin(), known.end(), s.ego_vclass) == known.end()) {
      std::string list;
      for (const auto& c : known) list += (list.empty() ? "" : ", ") + c;
      pr.add("ego.vclass: '" + s.ego_vclass + "' is not a SUMO vehicle class (one of: " + list +
             ")");
    }
  }
  if (!s.ego_destination.empty() && s.ego_start_edge.empty()) {
    pr.add("ego.destination needs ego.start_edge (where the route begins)");
  }
  if (root["episode"].is_table() && s.length_m <= 0 && s.length_s <= 0) {
    pr.add("[episode] needs length_m or length_s > 0");
  }
  pr.throw_if_any(file);
  return s;
}

std::string scenario_to_toml(const Scenario& s) {
  ScenarioText t;
  t.s = s;
  t.net = s.net_file;
  t.nodes = s.nodes_file;
  t.edges = s.edges_file;
  t.sumocfg = s.sumocfg_file;
  t.osm = s.osm_file;
  t.routes = s.route_files;
  std::string text = write_toml<ScenarioText>(kKeys, t, "", false);
  // No route is written as no key: the parser refuses an explicit empty one (a typo there
  // would otherwise mean "pick a route for me").
  if (s.ego_route.empty()) text.erase(text.find("route = []\n"), 11);
  return text;
}

Scenario load_scenario(const std::string& toml_path) {
  if (!fs::is_regular_file(toml_path)) throw Error(toml_path, "cannot open scenario file");
  const std::string abs = fs::absolute(toml_path).lexically_normal().string();
  return parse_scenario(read_text_file(abs, kMaxConfigFileBytes), abs,
                        fs::path(abs).parent_path().string());
}

std::vector<BuiltinScenario> builtin_scenarios() {
  std::vector<BuiltinScenario> out;
  for (std::size_t i = 0; i < kEmbeddedScenarioFileCount; ++i) {
    const EmbeddedFile& f = kEmbeddedScenarioFiles[i];
    const std::string path = f.path;
    if (!path.ends_with(".toml")) continue;
    // Name and description only: the referenced files exist once materialised.
    const toml::table t = toml::parse(f.text, path);
    out.push_back({t["name"].value_or(std::string()), t["description"].value_or(std::string())});
  }
  // The default first, the rest in name order.
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    if ((a.name == "oval") != (b.name == "oval")) return a.name == "oval";
    return a.name < b.name;
  });
  return out;
}

std::string default_scenario_name() { return "oval"; }

Scenario materialize_builtin(const std::string& name, const std::string& dir) {
  bool known = false;
  for (const auto& b : builtin_scenarios()) known = known || b.name == name;
  if (!known) {
    std::string names;
    for (const auto& b : builtin_scenarios()) names += (names.empty() ? "" : ", ") + b.name;
    std::string generated;
    for (const auto& f : generated_families())
      generated += (generated.empty() ? "" : ", ") + f.syntax;
    throw Error(name, "no such built-in scenario and no such file (built-ins: " + names +
                          "; generated: " + generated + ")");
  }
  fs::create_directories(dir);
  for (std::size_t i = 0; i < kEmbeddedScenarioFileCount; ++i) {
    const EmbeddedFile& f = kEmbeddedScenarioFiles[i];
    write_file_atomically(fs::path(dir) / f.path, f.text);
  }
  return load_scenario((fs::path(dir) / (name + ".toml")).string());
}

Scenario resolve_scenario(const std::string& name_or_file, const std::string& work_dir) {
  if (name_or_file.ends_with(".toml") || name_or_file.find('/') != std::string::npos ||
      fs::exists(name_or_file)) {
    return load_scenario(name_or_file);
  }
  return materialize_builtin(name_or_file, (fs::path(work_dir) / "builtin").string());
}

const std::vector<std::string>& sumo_vehicle_classes() {
  static const std::vector<std::string> kClasses = {
      "private",       "emergency", "authority", "army",     "vip",      "pedestrian", "passenger",
      "hov",           "taxi",      "bus",       "coach",    "delivery", "truck",      "trailer",
      "motorcycle",    "moped",     "bicycle",   "evehicle", "tram",     "rail_urban", "rail",
      "rail_electric", "rail_fast", "ship",      "custom1",  "custom2"};
  return kClasses;
}

Scenario scenario_for_net(const std::string& net_file, int vehicles, std::uint64_t seed) {
  if (!fs::is_regular_file(net_file)) throw Error(net_file, "network file does not exist");
  Scenario s;
  const std::string path = fs::absolute(net_file).lexically_normal().string();
  std::string stem = fs::path(net_file).filename().string();
  // The kind from the name; the name without its kind's suffix (osm.net.xml is "osm", so the
  // converted network is net_osm/osm.net.xml, not osm.net.xml.net.xml).
  const auto strip = [&stem](std::string_view suffix) {
    if (stem.size() <= suffix.size() || !stem.ends_with(suffix)) return false;
    stem.resize(stem.size() - suffix.size());
    return true;
  };
  if (strip(".sumocfg")) {
    s.sumocfg_file = path;
  } else if (strip(".osm") || strip(".osm.xml")) {
    s.osm_file = path;
  } else {
    s.net_file = path;
    if (!strip(".net.xml")) strip(".xml");
  }
  s.source_file = path;
  // A name for the work folder's paths, made plain whatever the user's file is called.
  s.name = plain_name_from(stem);
  s.description = "user network with an automatic route";
  s.traffic_vehicles = vehicles;
  s.seed = seed;
  return s;
}

std::string scenario_fingerprint(const Scenario& s) {
  Fnv1a64 h;
  std::vector<std::string> files = {s.source_file, s.net_file,     s.nodes_file,
                                    s.edges_file,  s.sumocfg_file, s.osm_file};
  files.insert(files.end(), s.route_files.begin(), s.route_files.end());
  for (const auto& f : files) {
    if (f.empty()) continue;
    const std::uint64_t v = file_fnv1a64(f);
    h.update(&v, sizeof v);
  }
  return hex64(h.value());
}

ScenarioChoice parse_scenario_choice(const std::string& spec) {
  ScenarioChoice c;
  c.scenario = spec;
  const std::string kSuffix = ":lane=";
  const auto at = spec.rfind(kSuffix);
  if (at == std::string::npos) return c;
  c.scenario = spec.substr(0, at);
  const std::string digits = spec.substr(at + kSuffix.size());
  c.lane = -2;  // malformed until proven otherwise
  if (!digits.empty() && digits.size() <= 2 &&
      digits.find_first_not_of("0123456789") == std::string::npos) {
    c.lane = std::stoi(digits);
  }
  return c;
}

Scenario prepare_scenario(const std::string& choice, const std::string& work_dir) {
  const ScenarioChoice c = parse_scenario_choice(choice);
  if (c.lane == -2 || c.scenario.empty()) {
    throw Error(choice, "expected NAME or NAME:lane=N with N in 0..99");
  }
  Scenario built;
  if (GeneratedSpec spec; parse_generated_name(c.scenario, spec)) {
    built = prepare_generated_scenario(spec, work_dir);
  } else {
    Scenario s = resolve_scenario(c.scenario, (fs::path(work_dir) / "src").string());
    s.fingerprint = scenario_fingerprint(s);
    built = convert_network(s, (fs::path(work_dir) / ("net_" + s.name)).string());
  }
  if (c.lane >= 0) {
    // Same network, another ego lane; the name (reports, episode attributes) says which,
    // without characters that SUMO tools read as host:port in file names.
    built.ego_lane = c.lane;
    built.name += "-lane" + std::to_string(c.lane);
  }
  return built;
}

Scenario prepare_network_scenario(const std::string& net_file, int vehicles, std::uint64_t seed,
                                  const std::string& work_dir) {
  Scenario s = scenario_for_net(net_file, vehicles, seed);
  s.fingerprint = scenario_fingerprint(s);
  return convert_network(s, (fs::path(work_dir) / ("net_" + s.name)).string());
}

}  // namespace alvinn::drive
