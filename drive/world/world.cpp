#include "drive/world/world.h"

#include <libsumo/libsumo.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <unordered_map>

#include "common/error.h"
#include "drive/world/link_query.h"
#include "drive/world/route_planner.h"

namespace alvinn::drive {
namespace {

constexpr const char* kEgoId = "ego";
constexpr const char* kEgoType = "alvinn_ego";
bool g_world_alive = false;

double sumo_angle_to_heading(double angle_deg) { return (90.0 - angle_deg) * M_PI / 180.0; }
double heading_to_sumo_angle(double heading_rad) { return 90.0 - heading_rad * 180.0 / M_PI; }

std::vector<Vec2> to_points(const libsumo::TraCIPositionVector& v) {
  std::vector<Vec2> out;
  out.reserve(v.value.size());
  for (const auto& p : v.value) out.push_back({p.x, p.y});
  return out;
}

// Runs one or more libsumo calls; whatever they throw (libsumo::TraCIException is a
// std::runtime_error) comes out as alvinn::Error naming the scenario's file and `what`.
template <class F>
auto translated(const std::string& source, const char* what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(source, std::string(what) + ": " + e.what());
  }
}

// When no lane of `edge` allows vehicle class `vclass`: the classes its lanes do allow
// ("bus, bicycle"); "" when some lane allows it (or SUMO cannot say).
std::string lane_classes_without(const std::string& edge, const std::string& vclass) {
  std::vector<std::string> allowed;
  try {
    const int n = libsumo::Edge::getLaneNumber(edge);
    for (int i = 0; i < n; ++i) {
      const std::vector<std::string> a = libsumo::Lane::getAllowed(edge + "_" + std::to_string(i));
      if (a.empty() || std::find(a.begin(), a.end(), vclass) != a.end()) return "";
      for (const auto& c : a)
        if (std::find(allowed.begin(), allowed.end(), c) == allowed.end()) allowed.push_back(c);
    }
  } catch (const std::exception&) {
    return "";
  }
  std::string text;
  for (const auto& c : allowed) text += (text.empty() ? "" : ", ") + c;
  return text;
}

std::string format_double(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

std::size_t World::cached_vehicle_count() const { return static_cache_.size(); }

World::World(const Scenario& scenario, const WorldOptions& options)
    : options_(options), rng_(options.seed * 0x9E3779B97F4A7C15ull + 17) {
  ALVINN_CHECK_MSG(!g_world_alive, "only one drive::World per process (libsumo is global)");
  step_s_ = 1.0 / scenario.control_hz;
  std::vector<std::string> cmd = {"sumo"};
  if (!scenario.sumocfg_file.empty()) {
    source_ = scenario.sumocfg_file;
    cmd.insert(cmd.end(), {"-c", scenario.sumocfg_file});
  } else {
    ALVINN_CHECK_MSG(!scenario.net_file.empty(), "convert_network() before World");
    source_ = scenario.net_file;
    cmd.insert(cmd.end(), {"-n", scenario.net_file});
  }
  // Errors name the user's own file: the network SUMO loads may be a scratch copy that is
  // gone by the time anyone reads the message.
  if (!scenario.source_file.empty()) source_ = scenario.source_file;
  if (!scenario.route_files.empty()) {
    std::string r;
    for (const auto& f : scenario.route_files) r += (r.empty() ? "" : ",") + f;
    cmd.insert(cmd.end(), {"-r", r});
  }
  cmd.insert(cmd.end(), {"--step-length",
                         format_double(step_s_),
                         "--seed",
                         std::to_string(options.seed % 2147483647u),
                         "--begin",
                         "0",
                         "--no-step-log",
                         "true",
                         "--no-warnings",
                         "true",
                         "--duration-log.disable",
                         "true",
                         "--xml-validation",
                         "never",
                         "--ignore-route-errors",
                         "true",
                         "--collision.action",
                         "warn",
                         "--verbose",
                         "false"});
  setenv("SUMO_HOME", "/usr/share/sumo", 0);
  try {
    libsumo::Simulation::start(cmd);
  } catch (const std::exception& e) {
    throw Error(source_, std::string("SUMO refused to start: ") + e.what());
  }
  g_world_alive = true;
  try {
    read_network();
  } catch (const std::exception& e) {
    libsumo::Simulation::close();
    g_world_alive = false;
    throw Error(source_, std::string("cannot read the network back from SUMO: ") + e.what());
  }
  if (network_.lanes.empty()) {
    libsumo::Simulation::close();
    g_world_alive = false;
    throw Error(source_, "the network has no lanes");
  }
  graph_ = std::make_unique<RoadGraph>(network_);
  double cum = 0;
  for (const auto& e : graph_->edge_ids()) {
    cum += graph_->length_m(e);
    spawn_edges_.push_back(e);
    spawn_cumulative_m_.push_back(cum);
  }
}

World::~World() {
  try {
    libsumo::Simulation::close();
  } catch (...) {
  }
  g_world_alive = false;
}

void World::read_network() {
  network_ = RoadNetwork{};
  const std::vector<std::string> lane_ids = libsumo::Lane::getIDList();
  network_.lanes.reserve(lane_ids.size());
  for (const auto& id : lane_ids) {
    LaneGeometry l;
    l.id = id;
    l.edge_id = libsumo::Lane::getEdgeID(id);
    l.internal = !l.edge_id.empty() && l.edge_id[0] == ':';
    const auto us = id.rfind('_');
    l.index = us == std::string::npos ? 0 : std::atoi(id.c_str() + us + 1);
    l.shape = to_points(libsumo::Lane::getShape(id));
    l.width_m = libsumo::Lane::getWidth(id);
    l.speed_limit_mps = libsumo::Lane::getMaxSpeed(id);
    l.length_m = libsumo::Lane::getLength(id);
    for (const auto& c : libsumo::Lane::getLinks(id)) {
      l.links.push_back({c.approachedLane, c.direction == "t"});
    }
    network_.lanes.push_back(std::move(l));
  }
  std::sort(network_.lanes.begin(), network_.lanes.end(),
            [](const LaneGeometry& a, const LaneGeometry& b) { return a.id < b.id; });
  std::vector<std::string> junction_ids = libsumo::Junction::getIDList();
  std::sort(junction_ids.begin(), junction_ids.end());
  for (const auto& id : junction_ids) {
    network_.junctions.push_back({id, to_points(libsumo::Junction::getShape(id))});
  }
  bool first = true;
  auto grow = [&](const Vec2& p) {
    if (first) {
      network_.min = network_.max = p;
      first = false;
    }
    network_.min = {std::min(network_.min.x, p.x), std::min(network_.min.y, p.y)};
    network_.max = {std::max(network_.max.x, p.x), std::max(network_.max.y, p.y)};
  };
  for (const auto& l : network_.lanes) {
    for (const auto& p : l.shape) grow(p);
  }
  for (const auto& j : network_.junctions) {
    for (const auto& p : j.shape) grow(p);
  }
}

void World::add_ego(const std::vector<std::string>& route, int lane) {
  ALVINN_CHECK(!has_ego_ && !route.empty());
  try {
    libsumo::VehicleType::copy("DEFAULT_VEHTYPE", kEgoType);
    libsumo::VehicleType::setLength(kEgoType, options_.ego_length_m);
    libsumo::VehicleType::setWidth(kEgoType, options_.ego_width_m);
    libsumo::VehicleType::setColor(kEgoType, libsumo::TraCIColor(255, 40, 40, 255));
    libsumo::Route::add("ego_route", route);
    const int lanes = static_cast<int>(graph_->lanes(route[0]).size());
    libsumo::Vehicle::add(kEgoId, "ego_route", kEgoType, "now",
                          std::to_string(std::clamp(lane, 0, std::max(0, lanes - 1))), "base", "0");
    libsumo::Vehicle::setSpeedMode(kEgoId, 0);
    libsumo::Vehicle::setLaneChangeMode(kEgoId, 0);
  } catch (const std::exception& e) {
    // SUMO's words ("Invalid departlane definition") in the user's: the usual cause is an
    // edge whose lanes are all for other vehicle classes (OSM: bus lanes, cycle tracks).
    const std::string classes = lane_classes_without(route[0], "passenger");
    if (!classes.empty()) {
      throw Error(source_, "the ego (a passenger car) cannot start on edge '" + route[0] +
                               "': its lanes allow only " + classes +
                               "; start the ego on a road open to cars (ego.route or "
                               "ego.start_edge)");
    }
    throw Error(source_, "SUMO could not put the ego on lane " + std::to_string(lane) +
                             " of edge '" + route[0] +
                             "' at the start of its route (SUMO: " + e.what() + ")");
  }
  has_ego_ = true;
}

void World::set_traffic(int count) {
  traffic_target_ = count;
  for (int i = 0; i < count; ++i) add_traffic_vehicle();
}

void World::add_traffic_vehicle() {
  if (spawn_edges_.empty()) return;
  const double total = spawn_cumulative_m_.back();
  const double pick = std::uniform_real_distribution<double>(0, total)(rng_);
  const auto it = std::upper_bound(spawn_cumulative_m_.begin(), spawn_cumulative_m_.end(), pick);
  const std::string& start = spawn_edges_[std::min<std::size_t>(it - spawn_cumulative_m_.begin(),
                                                                spawn_edges_.size() - 1)];
  const std::vector<std::string> route = random_route(*graph_, start, rng_, 30000.0, 2000);
  std::string id = "t";
  id += std::to_string(traffic_counter_++);
  std::string route_id = "r_";
  route_id += id;
  try {
    libsumo::Route::add(route_id, route);
    libsumo::Vehicle::add(id, route_id, "DEFAULT_VEHTYPE", "now", "random", "random_free", "max");
  } catch (const std::exception& e) {
    throw Error(source_, std::string("SUMO rejected a traffic vehicle: ") + e.what());
  }
}

void World::set_ego(const EgoPose& pose) {
  ALVINN_CHECK(has_ego_);
  const double fx = pose.x + options_.ego_front_offset_m * std::cos(pose.heading_rad);
  const double fy = pose.y + options_.ego_front_offset_m * std::sin(pose.heading_rad);
  translated(source_, "SUMO refused the ego's pose", [&] {
    libsumo::Vehicle::setSpeed(kEgoId, pose.speed_mps);
    libsumo::Vehicle::moveToXY(kEgoId, "", 0, fx, fy, heading_to_sumo_angle(pose.heading_rad), 2);
  });
}

void World::step() {
  const std::vector<std::string> arrived = translated(source_, "SUMO failed a step", [&] {
    libsumo::Simulation::step();
    time_s_ = libsumo::Simulation::getTime();
    return libsumo::Simulation::getArrivedIDList();
  });
  // Vehicles that left the network never come back under their id: forget what was cached.
  for (const auto& id : arrived) static_cache_.erase(id);
  if (traffic_target_ > 0) {
    for (std::size_t i = 0; i < arrived.size(); ++i) add_traffic_vehicle();
  }
  translated(source_, "cannot read the traffic from SUMO", [&] { read_vehicles(); });
}

void World::read_vehicles() {
  ids_ = libsumo::Vehicle::getIDList();
  auto& cache = static_cache_;
  std::size_t n = 0;
  vehicles_.resize(ids_.size());
  for (const auto& id : ids_) {
    if (id == kEgoId) continue;
    auto it = cache.find(id);
    if (it == cache.end()) {
      const auto c = libsumo::Vehicle::getColor(id);
      StaticInfo s{
          libsumo::Vehicle::getTypeID(id), libsumo::Vehicle::getLength(id),
          libsumo::Vehicle::getWidth(id), libsumo::Vehicle::getHeight(id),
          (unsigned(c.a) << 24) | (unsigned(c.b) << 16) | (unsigned(c.g) << 8) | unsigned(c.r)};
      it = cache.emplace(id, std::move(s)).first;
    }
    const StaticInfo& s = it->second;
    const auto p = libsumo::Vehicle::getPosition(id);
    const double h = sumo_angle_to_heading(libsumo::Vehicle::getAngle(id));
    VehicleState& v = vehicles_[n++];
    v.id = id;
    v.type = s.type;
    v.heading_rad = std::remainder(h, 2 * M_PI);
    // SUMO reports the front bumper; move back half a length to the centre.
    v.x = p.x - 0.5 * s.length_m * std::cos(h);
    v.y = p.y - 0.5 * s.length_m * std::sin(h);
    v.speed_mps = libsumo::Vehicle::getSpeed(id);
    v.length_m = s.length_m;
    v.width_m = s.width_m;
    v.height_m = s.height_m;
    v.rgba = s.rgba;
  }
  vehicles_.resize(n);
}

// drive/world/link_query.h: here because only this file may include libsumo.
namespace {

bool link_is_red(char c) { return c == 'r' || c == 'u'; }
bool link_yields(char c) { return c == 'g' || c == 'm' || c == '=' || c == 's' || c == 'w'; }

}  // namespace

LinkStatus query_link(const World& world, const std::string& from_lane, const std::string& to_lane,
                      double yield_horizon_s) {
  (void)world;  // proof that SUMO is running in this process
  LinkStatus out;
  try {
    std::string via;
    for (const auto& c : libsumo::Lane::getLinks(from_lane)) {
      if (c.approachedLane != to_lane) continue;
      out.found = true;
      out.state = c.state.empty() ? '?' : c.state[0];
      via = c.approachedInternal;
      break;
    }
    if (!out.found) return out;
    out.red = link_is_red(out.state);
    out.must_yield = link_yields(out.state);
    out.signalled = std::string("GgyruoO").find(out.state) != std::string::npos;
    if (!out.must_yield) return out;

    // Priority vehicles already crossing our path inside the junction.
    if (!via.empty()) {
      for (const auto& foe_lane : libsumo::Lane::getInternalFoes(via)) {
        for (const auto& id : libsumo::Lane::getLastStepVehicleIDs(foe_lane)) {
          if (id == kEgoId) continue;
          out.foe_id = id;
          out.foe_eta_s = 0;
          return out;
        }
      }
    }
    // Priority vehicles about to enter it.
    double best = std::numeric_limits<double>::infinity();
    for (const auto& foe_lane : libsumo::Lane::getFoes(from_lane, to_lane)) {
      const double len = libsumo::Lane::getLength(foe_lane);
      for (const auto& id : libsumo::Lane::getLastStepVehicleIDs(foe_lane)) {
        if (id == kEgoId) continue;
        const double v = libsumo::Vehicle::getSpeed(id);
        if (v < 0.5) continue;  // waiting: it is not coming
        const double eta = std::max(0.0, len - libsumo::Vehicle::getLanePosition(id)) / v;
        if (eta <= yield_horizon_s && eta < best) {
          best = eta;
          out.foe_id = id;
          out.foe_eta_s = eta;
        }
      }
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error("SUMO lane " + from_lane, std::string("reading its connections: ") + e.what());
  }
  return out;
}


}  // namespace alvinn::drive
