#include "drive/world/scenario.h"

#include <toml++/toml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/error.h"
#include "drive/world/embedded_scenarios.h"
#include "drive/world/subprocess.h"

namespace fs = std::filesystem;

namespace alvinn::drive {
namespace {

// Collects every problem of one file so that they are reported together.
struct Problems {
  std::vector<std::string> list;
  void add(std::string p) { list.push_back(std::move(p)); }
};

std::string resolve_path(const std::string& base_dir, const std::string& p) {
  fs::path path(p);
  if (path.is_relative()) path = fs::path(base_dir) / path;
  return fs::absolute(path).lexically_normal().string();
}

// Reads an optional string; reports a wrong type.
std::string get_string(const toml::table& t, const char* section, const char* key, Problems& pr) {
  const toml::node* n = t.get(key);
  if (!n) return "";
  if (!n->is_string()) {
    pr.add(std::string(section) + key + ": expected a string");
    return "";
  }
  return n->value<std::string>().value_or("");
}

// Reads an optional number (integer or float); reports a wrong type or a value outside [lo, hi].
double get_number(const toml::table& t, const char* section, const char* key, double def, double lo,
                  double hi, Problems& pr) {
  const toml::node* n = t.get(key);
  if (!n) return def;
  if (!n->is_number()) {
    pr.add(std::string(section) + key + ": expected a number");
    return def;
  }
  const double v = n->value<double>().value_or(def);
  if (!(v >= lo && v <= hi)) {
    std::ostringstream os;
    os << section << key << ": " << v << " is outside [" << lo << ", " << hi << "]";
    pr.add(os.str());
  }
  return v;
}

bool get_bool(const toml::table& t, const char* section, const char* key, bool def, Problems& pr) {
  const toml::node* n = t.get(key);
  if (!n) return def;
  if (!n->is_boolean()) {
    pr.add(std::string(section) + key + ": expected true or false");
    return def;
  }
  return n->value<bool>().value_or(def);
}

void check_keys(const toml::table& t, const char* section, std::initializer_list<const char*> known,
                Problems& pr) {
  for (const auto& [k, v] : t) {
    bool ok = false;
    for (const char* n : known) ok = ok || k.str() == n;
    if (!ok) pr.add(std::string("unknown key '") + section + std::string(k.str()) + "'");
  }
}

const toml::table* get_table(const toml::table& t, const char* key, Problems& pr) {
  const toml::node* n = t.get(key);
  if (!n) return nullptr;
  if (!n->is_table()) {
    pr.add(std::string("[") + key + "]: expected a table");
    return nullptr;
  }
  return n->as_table();
}

void require_file(const std::string& path, const char* what, Problems& pr) {
  if (!fs::is_regular_file(path)) pr.add(std::string(what) + " '" + path + "' does not exist");
}

}  // namespace

Scenario parse_scenario(std::string_view text, const std::string& file,
                        const std::string& base_dir) {
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << "malformed TOML at line " << e.source().begin.line << ", column "
       << e.source().begin.column << ": " << e.description();
    throw Error(file, os.str());
  }
  Problems pr;
  Scenario s;
  s.source_file = file;
  check_keys(
      root, "",
      {"name", "description", "seed", "network", "traffic", "ego", "episode", "intervention"}, pr);
  s.name = get_string(root, "", "name", pr);
  if (s.name.empty()) s.name = fs::path(file).stem().string();
  s.description = get_string(root, "", "description", pr);
  s.seed = static_cast<std::uint64_t>(get_number(root, "", "seed", 1, 0, 9.0e15, pr));

  if (const toml::table* net = get_table(root, "network", pr)) {
    check_keys(*net, "network.", {"net", "nodes", "edges", "sumocfg"}, pr);
    const std::string n = get_string(*net, "network.", "net", pr);
    const std::string nod = get_string(*net, "network.", "nodes", pr);
    const std::string edg = get_string(*net, "network.", "edges", pr);
    const std::string cfg = get_string(*net, "network.", "sumocfg", pr);
    const int kinds = !n.empty() + (!nod.empty() || !edg.empty()) + !cfg.empty();
    if (kinds != 1) {
      pr.add("[network] needs exactly one of: net, nodes + edges, sumocfg");
    } else if (!n.empty()) {
      s.net_file = resolve_path(base_dir, n);
      require_file(s.net_file, "network.net", pr);
    } else if (!cfg.empty()) {
      s.sumocfg_file = resolve_path(base_dir, cfg);
      require_file(s.sumocfg_file, "network.sumocfg", pr);
    } else if (nod.empty() || edg.empty()) {
      pr.add("[network] nodes and edges go together");
    } else {
      s.nodes_file = resolve_path(base_dir, nod);
      s.edges_file = resolve_path(base_dir, edg);
      require_file(s.nodes_file, "network.nodes", pr);
      require_file(s.edges_file, "network.edges", pr);
    }
  } else {
    pr.add("missing [network] table");
  }

  if (const toml::table* tr = get_table(root, "traffic", pr)) {
    check_keys(*tr, "traffic.", {"vehicles", "routes"}, pr);
    s.traffic_vehicles = static_cast<int>(get_number(*tr, "traffic.", "vehicles", 0, 0, 2000, pr));
    if (const toml::node* r = tr->get("routes")) {
      if (const toml::array* a = r->as_array()) {
        for (const auto& e : *a) {
          if (!e.is_string()) {
            pr.add("traffic.routes: expected a list of file names");
            continue;
          }
          s.route_files.push_back(resolve_path(base_dir, *e.value<std::string>()));
          require_file(s.route_files.back(), "traffic.routes", pr);
        }
      } else {
        pr.add("traffic.routes: expected a list of file names");
      }
    }
  }

  if (const toml::table* ego = get_table(root, "ego", pr)) {
    check_keys(*ego, "ego.", {"route", "loop", "start_edge", "lane", "target_speed_mps"}, pr);
    if (const toml::node* r = ego->get("route")) {
      const toml::array* a = r->as_array();
      if (!a || a->empty()) pr.add("ego.route: expected a non-empty list of edge ids");
      if (a) {
        for (const auto& e : *a) {
          if (e.is_string()) {
            s.ego_route.push_back(*e.value<std::string>());
          } else {
            pr.add("ego.route: every entry must be an edge id string");
          }
        }
      }
    }
    s.ego_loop = get_bool(*ego, "ego.", "loop", false, pr);
    s.ego_start_edge = get_string(*ego, "ego.", "start_edge", pr);
    if (!s.ego_route.empty() && !s.ego_start_edge.empty()) {
      pr.add("ego: give either route or start_edge, not both");
    }
    s.ego_lane = static_cast<int>(get_number(*ego, "ego.", "lane", 0, 0, 16, pr));
    s.target_speed_mps = get_number(*ego, "ego.", "target_speed_mps", 13.0, 1.0, 40.0, pr);
  }

  if (const toml::table* ep = get_table(root, "episode", pr)) {
    check_keys(*ep, "episode.", {"control_hz", "length_m", "length_s"}, pr);
    s.control_hz = get_number(*ep, "episode.", "control_hz", 10, 1, 100, pr);
    s.length_m = get_number(*ep, "episode.", "length_m", 2000, 0, 1e6, pr);
    s.length_s = get_number(*ep, "episode.", "length_s", 0, 0, 1e6, pr);
    if (s.length_m <= 0 && s.length_s <= 0) pr.add("[episode] needs length_m or length_s > 0");
  }

  if (const toml::table* iv = get_table(root, "intervention", pr)) {
    check_keys(*iv, "intervention.", {"max_offset_m", "collision"}, pr);
    s.max_offset_m = get_number(*iv, "intervention.", "max_offset_m", 1.0, 0.1, 10, pr);
    s.collision_intervention = get_bool(*iv, "intervention.", "collision", true, pr);
  }

  if (!pr.list.empty()) {
    std::string msg = std::to_string(pr.list.size()) + " problem(s):";
    for (const auto& p : pr.list) msg += "\n  - " + p;
    throw Error(file, msg);
  }
  return s;
}

Scenario load_scenario(const std::string& toml_path) {
  std::ifstream in(toml_path, std::ios::binary);
  if (!in) throw Error(toml_path, "cannot open scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string abs = fs::absolute(toml_path).lexically_normal().string();
  return parse_scenario(ss.str(), abs, fs::path(abs).parent_path().string());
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
    throw Error(name, "no such built-in scenario and no such file (built-ins: " + names + ")");
  }
  fs::create_directories(dir);
  for (std::size_t i = 0; i < kEmbeddedScenarioFileCount; ++i) {
    const EmbeddedFile& f = kEmbeddedScenarioFiles[i];
    const fs::path out = fs::path(dir) / f.path;
    std::ofstream o(out, std::ios::binary);
    o << f.text;
    if (!o) throw Error(out.string(), "cannot write built-in scenario file");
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

Scenario scenario_for_net(const std::string& net_file, int vehicles, std::uint64_t seed) {
  if (!fs::is_regular_file(net_file)) throw Error(net_file, "network file does not exist");
  Scenario s;
  s.net_file = fs::absolute(net_file).lexically_normal().string();
  s.source_file = s.net_file;
  s.name = fs::path(net_file).filename().string();
  s.description = "user network with an automatic route";
  s.traffic_vehicles = vehicles;
  s.seed = seed;
  return s;
}

Scenario build_network(const Scenario& in, const std::string& work_dir) {
  Scenario s = in;
  if (!in.sumocfg_file.empty()) return s;  // SUMO reads the configuration as it is
  fs::create_directories(work_dir);
  const std::string out = (fs::path(work_dir) / (s.name + ".net.xml")).string();
  const std::string log = (fs::path(work_dir) / (s.name + ".netconvert.log")).string();
  std::vector<std::string> argv = {"netconvert"};
  std::string input;
  if (!in.net_file.empty()) {
    argv.insert(argv.end(), {"-s", in.net_file});
    input = in.net_file;
  } else {
    argv.insert(argv.end(), {"-n", in.nodes_file, "-e", in.edges_file});
    input = in.edges_file;
  }
  argv.insert(argv.end(), {"--no-internal-links", "true", "--no-warnings", "true", "-o", out});
  fs::remove(log);
  const int rc = run_command(argv, log);
  if (rc != 0 || !fs::is_regular_file(out)) {
    fs::remove(out);
    throw Error(input, "netconvert refused the network (exit " + std::to_string(rc) +
                           "): " + tail_of_file(log, 4));
  }
  s.net_file = out;
  return s;
}

}  // namespace alvinn::drive
