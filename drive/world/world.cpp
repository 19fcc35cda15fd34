#include "drive/world/world.h"

#include <libsumo/libsumo.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <set>
#include <unordered_map>

#include "common/error.h"
#include "drive/world/route_planner.h"

namespace alvinn::drive {
namespace {

constexpr const char* kEgoId = "ego";
constexpr const char* kEgoType = "alvinn_ego";
constexpr double kOnLaneMarginM = 0.5;  // [m] beyond its half width a point is still on a lane
constexpr double kLostM = 30.0;         // [m] a front this far from its edge's lanes has left it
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

// Squared distance from `p` to polyline `shape` [m^2].
double distance2_to(const std::vector<Vec2>& shape, Vec2 p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < shape.size(); ++i) {
    const Vec2 a = shape[i], b = shape[i + 1];
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double len2 = dx * dx + dy * dy;
    const double t =
        len2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
    const double ex = a.x + t * dx - p.x, ey = a.y + t * dy - p.y;
    best = std::min(best, ex * ex + ey * ey);
  }
  return best;
}

// Whether `p` lies beyond the end of polyline `shape` (its nearest point on the shape is
// the end).
bool beyond_end(const std::vector<Vec2>& shape, Vec2 p) {
  if (shape.size() < 2) return false;
  const Vec2 a = shape[shape.size() - 2], b = shape.back();
  const double dx = b.x - a.x, dy = b.y - a.y, len = std::hypot(dx, dy);
  if (len < 1e-9 || (p.x - b.x) * dx + (p.y - b.y) * dy <= 0) return false;
  return distance2_to(shape, p) >= distance2_to({a, b}, p) - 1e-9;  // else nearer elsewhere
}

// The end of polyline `shape` (a point 0.1 m before it) when `p` lies beyond that end, else
// `p` itself.
Vec2 clamped_to_end(const std::vector<Vec2>& shape, Vec2 p) {
  if (!beyond_end(shape, p)) return p;
  const Vec2 a = shape[shape.size() - 2], b = shape.back();
  const double dx = b.x - a.x, dy = b.y - a.y, len = std::hypot(dx, dy);
  const double back = std::min(0.1, len);
  return {b.x - back * dx / len, b.y - back * dy / len};
}

// A traffic vehicle type: its own id, size [m], dynamics [m/s, m/s^2], driver imperfection
// (SUMO's sigma) and colour. All share the ego's vehicle class.
struct TrafficType {
  const char* id;
  double length_m, width_m, height_m, max_speed_mps, accel, decel, sigma, speed_dev;
  unsigned char r, g, b;
};
constexpr TrafficType kTrafficTypes[] = {
    {"alvinn_car", 4.5, 1.8, 1.5, 50, 2.6, 4.5, 0.5, 0.1, 230, 220, 40},
    {"alvinn_compact", 3.8, 1.7, 1.5, 45, 3.0, 5.0, 0.5, 0.1, 60, 120, 220},
    {"alvinn_sporty", 4.6, 1.85, 1.3, 60, 3.5, 6.0, 0.3, 0.15, 250, 250, 250},
    {"alvinn_van", 5.5, 2.0, 2.2, 36, 2.0, 4.0, 0.6, 0.08, 90, 90, 90},
};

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
  // Diagnostics: SUMO's own trace of every vehicle (positions, lanes, speeds) when asked.
  if (const char* fcd = std::getenv("ALVINN_SUMO_FCD"); fcd && *fcd) {
    cmd.insert(cmd.end(), {"--fcd-output", fcd});
  }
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
  {
    std::unordered_map<std::string, const LaneGeometry*> by_id;
    for (const LaneGeometry& l : network_.lanes) by_id.emplace(l.id, &l);
    for (const LaneGeometry& l : network_.lanes) {
      for (const LaneLink& k : l.links) {
        const auto to = by_id.find(k.lane_id);
        if (to != by_id.end())
          links_into_edge_[to->second->edge_id].push_back({&l, to->second, &k});
      }
    }
  }
  if (network_.lanes.empty()) {
    libsumo::Simulation::close();
    g_world_alive = false;
    throw Error(source_, "the network has no lanes");
  }
  if (options.for_ego) {
    try {
      choose_ego_vclass(scenario.ego_vclass);
    } catch (...) {
      libsumo::Simulation::close();
      g_world_alive = false;
      throw;
    }
    // Only the lanes open to the ego's class (RoadGraph leaves the others out).
    graph_ = std::make_unique<RoadGraph>(network_, ego_vclass_);
  } else {
    graph_ = std::make_unique<RoadGraph>(network_);
  }
  double cum = 0;
  for (const auto& e : graph_->edge_ids()) {
    cum += graph_->length_m(e);
    spawn_edges_.push_back(e);
    spawn_cumulative_m_.push_back(cum);
  }
}

void World::choose_ego_vclass(const std::string& requested) {
  // The classes the (normal) lanes allow; a lane open to all lets any class drive.
  std::set<std::string> classes;
  bool any_open_to_all = false;
  for (const auto& l : network_.lanes) {
    if (l.internal) continue;
    if (l.allowed.empty()) any_open_to_all = true;
    classes.insert(l.allowed.begin(), l.allowed.end());
  }
  const auto allowed_somewhere = [&](const std::string& c) {
    return any_open_to_all || classes.count(c) > 0;
  };
  std::string list;
  for (const auto& c : classes) list += (list.empty() ? "" : ", ") + c;
  if (!requested.empty()) {
    if (!allowed_somewhere(requested)) {
      throw Error(source_, "no lane of the network is open to the ego's vehicle class '" +
                               requested + "' (ego.vclass); its lanes allow only: " + list);
    }
    ego_vclass_ = requested;
    return;
  }
  if (allowed_somewhere("passenger")) {
    ego_vclass_ = "passenger";
    return;
  }
  // No lane for cars: a network open to one class of motor vehicle (a circuit for "vip",
  // a busway) is driven as that class; pedestrians and bicycles are never the ego's.
  std::vector<std::string> motor;
  for (const auto& c : classes)
    if (c != "pedestrian" && c != "bicycle") motor.push_back(c);
  if (motor.size() == 1) {
    ego_vclass_ = motor.front();
    return;
  }
  throw Error(source_,
              "no lane of the network is open to passenger cars (the ego's class "
              "unless the scenario names another in ego.vclass); its lanes allow "
              "only: " +
                  (list.empty() ? std::string("nothing") : list));
}

const std::vector<World::LinkRef>& World::links_into_edge(const std::string& edge_id) const {
  static const std::vector<LinkRef> kNone;
  const auto it = links_into_edge_.find(edge_id);
  return it == links_into_edge_.end() ? kNone : it->second;
}

std::string World::ego_lane_id() const {
  if (!has_ego_) return "";
  try {
    return libsumo::Vehicle::getLaneID(kEgoId);
  } catch (const std::exception&) {
    return "";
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
      const std::string& st = c.state;
      const bool signalled = st.find_first_of("Ggyruo") != std::string::npos;
      const bool yields = st.find_first_of("swm=") != std::string::npos;
      l.links.push_back({c.approachedLane, c.direction == "t", signalled, yields});
    }
    l.allowed = libsumo::Lane::getAllowed(id);
    network_.lanes.push_back(std::move(l));
  }
  std::sort(network_.lanes.begin(), network_.lanes.end(),
            [](const LaneGeometry& a, const LaneGeometry& b) { return a.id < b.id; });
  std::vector<std::string> junction_ids = libsumo::Junction::getIDList();
  std::sort(junction_ids.begin(), junction_ids.end());
  for (const auto& id : junction_ids) {
    network_.junctions.push_back({id, to_points(libsumo::Junction::getShape(id))});
  }
  network_.traffic_lights = static_cast<int>(libsumo::TrafficLight::getIDList().size());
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
  ALVINN_CHECK(!has_ego_ && !route.empty() && !ego_vclass_.empty());
  const auto& lanes = graph_->lanes(route[0]);
  if (lanes.empty()) {
    throw Error(source_, "the ego's route starts on edge '" + route[0] +
                             "', which has no lane open to the ego's vehicle class '" +
                             ego_vclass_ + "'");
  }
  // SUMO's lane index of the ego's lane among those open to it.
  const int sumo_lane =
      lanes[std::clamp<std::size_t>(lane < 0 ? 0 : lane, 0, lanes.size() - 1)]->index;
  try {
    libsumo::VehicleType::copy("DEFAULT_VEHTYPE", kEgoType);
    libsumo::VehicleType::setVehicleClass(kEgoType, ego_vclass_);
    libsumo::VehicleType::setLength(kEgoType, options_.ego_length_m);
    libsumo::VehicleType::setWidth(kEgoType, options_.ego_width_m);
    libsumo::VehicleType::setColor(kEgoType, libsumo::TraCIColor(255, 40, 40, 255));
    libsumo::Route::add("ego_route", route);
    libsumo::Vehicle::add(kEgoId, "ego_route", kEgoType, "now", std::to_string(sumo_lane), "base",
                          "0");
    libsumo::Vehicle::setSpeedMode(kEgoId, 0);
    libsumo::Vehicle::setLaneChangeMode(kEgoId, 0);
  } catch (const std::exception& e) {
    throw Error(source_, "SUMO could not put the ego (vehicle class '" + ego_vclass_ +
                             "') on lane " + std::to_string(sumo_lane) + " of edge '" + route[0] +
                             "' at the start of its route (SUMO: " + e.what() + ")");
  }
  ego_route_ = route;
  ego_route_index_ = 0;
  ego_held_lane_ = -1;
  has_ego_ = true;
}

void World::add_traffic_types() {
  if (!traffic_types_.empty()) return;
  const std::string vclass = ego_vclass_.empty() ? "passenger" : ego_vclass_;
  translated(source_, "SUMO refused a traffic vehicle type", [&] {
    for (const TrafficType& t : kTrafficTypes) {
      libsumo::VehicleType::copy("DEFAULT_VEHTYPE", t.id);
      libsumo::VehicleType::setVehicleClass(t.id, vclass);
      libsumo::VehicleType::setLength(t.id, t.length_m);
      libsumo::VehicleType::setWidth(t.id, t.width_m);
      libsumo::VehicleType::setHeight(t.id, t.height_m);
      libsumo::VehicleType::setMaxSpeed(t.id, t.max_speed_mps);
      libsumo::VehicleType::setAccel(t.id, t.accel);
      libsumo::VehicleType::setDecel(t.id, t.decel);
      libsumo::VehicleType::setImperfection(t.id, t.sigma);
      libsumo::VehicleType::setSpeedDeviation(t.id, t.speed_dev);
      libsumo::VehicleType::setColor(t.id, libsumo::TraCIColor(t.r, t.g, t.b, 255));
      traffic_types_.push_back(t.id);
    }
  });
}

void World::set_traffic(int count) {
  traffic_target_ = count;
  if (count > 0) add_traffic_types();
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
  // Three in four are cars of some kind, one in four a van; each its own speed factor.
  const std::size_t pick_type = std::uniform_int_distribution<std::size_t>(0, 7)(rng_);
  const std::string& type = traffic_types_[pick_type < 6 ? pick_type % 3 : 3];
  try {
    libsumo::Route::add(route_id, route);
    libsumo::Vehicle::add(id, route_id, type, "now", "random", "random_free", "random");
  } catch (const std::exception& e) {
    throw Error(source_, std::string("SUMO rejected a traffic vehicle: ") + e.what());
  }
}

void World::set_ego(const EgoPose& pose) {
  ALVINN_CHECK(has_ego_);
  const double fx = pose.x + options_.ego_front_offset_m * std::cos(pose.heading_rad);
  const double fy = pose.y + options_.ego_front_offset_m * std::sin(pose.heading_rad);
  // The edge of the route SUMO has the ego on: this one until its rear bumper has reached a
  // lane of one of the next two. A junction without internal lanes lies between two edges;
  // while any of the ego is inside it, SUMO must see the ego on the lane it came from,
  // approaching the link: on the next edge SUMO counts the link as passed and lets a car
  // that gave way go into the junction, where the ego's rear still is. The lane on that edge
  // is the one nearest to the front bumper (a lane change moves over when the front does).
  // Without an edge SUMO, mapping by position alone (keepRoute 2), has the ego off the
  // network in every junction, where traffic neither yields to it nor sees it.
  const double back_m = options_.ego_length_m - options_.ego_front_offset_m;
  const Vec2 rear{pose.x - back_m * std::cos(pose.heading_rad),
                  pose.y - back_m * std::sin(pose.heading_rad)};
  // A car whose rear never reaches the next lane (it drove off the path) moves on once its
  // front is on that lane and far from this edge's.
  double front_to_here = std::numeric_limits<double>::infinity();
  double rear_to_here = std::numeric_limits<double>::infinity();
  for (const LaneGeometry* l : graph_->lanes(ego_route_[ego_route_index_])) {
    front_to_here = std::min(front_to_here, distance2_to(l->shape, {fx, fy}));
    rear_to_here = std::min(rear_to_here, distance2_to(l->shape, rear));
  }
  const bool lost = front_to_here > kLostM * kLostM;
  // The nearest qualifying edge of the route wins, and only where the rear is nearer to it
  // than to this edge (where two edges meet end to end the rear is on both); a looped route
  // names the edge it is on again a lap later, which is not the next one.
  std::size_t best_edge = ego_route_index_;
  for (std::size_t i = ego_route_index_ + 1;
       i < ego_route_.size() && i <= ego_route_index_ + 2 && best_edge == ego_route_index_; ++i) {
    if (ego_route_[i] == ego_route_[ego_route_index_]) continue;
    for (const LaneGeometry* l : graph_->lanes(ego_route_[i])) {
      const double reach = 0.5 * l->width_m + kOnLaneMarginM;
      const double d2 = distance2_to(l->shape, rear);
      if ((d2 <= reach * reach && d2 < rear_to_here) ||
          (lost && distance2_to(l->shape, {fx, fy}) <= reach * reach)) {
        best_edge = i;
      }
    }
  }
  double best = std::numeric_limits<double>::infinity();
  const LaneGeometry* lane = nullptr;
  const LaneGeometry* held = nullptr;
  for (const LaneGeometry* l : graph_->lanes(ego_route_[best_edge])) {
    if (best_edge == ego_route_index_ && l->index == ego_held_lane_) held = l;
    const double d2 = distance2_to(l->shape, {fx, fy});
    if (d2 < best - 1e-9) {
      best = d2;
      lane = l;
    }
  }
  // In the junction (the front past the end of the lane it came by) the ego stays on that
  // lane: in a turn the front swings nearer to another lane's end, and SUMO would then have
  // the ego on a lane it never took, so that the car following it on its real lane sees no
  // leader and drives through it across the junction.
  if (held && lane != held && beyond_end(held->shape, {fx, fy})) lane = held;
  ego_route_index_ = best_edge;
  ego_held_lane_ = lane ? lane->index : -1;
  // SUMO takes the edge as a hint only and maps the position to the nearest lane of the
  // route: with the front already past the lane's end (in the junction) the ego is placed
  // at that end, where SUMO has it wait to pass the link.
  const Vec2 at = lane ? clamped_to_end(lane->shape, {fx, fy}) : Vec2{fx, fy};
  translated(source_, "SUMO refused the ego's pose", [&] {
    libsumo::Vehicle::setSpeed(kEgoId, pose.speed_mps);
    libsumo::Vehicle::moveToXY(kEgoId, ego_route_[best_edge], lane ? lane->index : 0, at.x, at.y,
                               heading_to_sumo_angle(pose.heading_rad), 1);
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
  if (options_.traffic_patience_s > 0) {
    // Only vehicles that have stood still longer than the patience are looked at further.
    std::vector<std::string> stalled;
    for (const VehicleState& v : vehicles_) {
      const auto it = static_cache_.find(v.id);
      if (it != static_cache_.end() && it->second.stopped_since_s >= 0 &&
          time_s_ - it->second.stopped_since_s > options_.traffic_patience_s) {
        stalled.push_back(v.id);
      }
    }
    if (!stalled.empty()) {
      translated(source_, "cannot remove a stalled traffic vehicle from SUMO",
                 [&] { remove_stalled_traffic(stalled); });
    }
  }
}

void World::remove_stalled_traffic(const std::vector<std::string>& stalled) {
  constexpr double kQueueM = 15.0;  // [m] a vehicle this near ahead makes it part of a queue
  bool removed = false;
  for (const std::string& id : stalled) {
    // The head of its queue: a vehicle waiting behind another (or behind the ego) waits for
    // that one, which is removed first if it is stalled itself.
    if (!libsumo::Vehicle::getLeader(id, kQueueM).first.empty()) continue;
    // Nor one that keeps a stop its route gives it (a route file's <stop>).
    if ((libsumo::Vehicle::getStopState(id) & 1) != 0) continue;
    // Not waiting for its green light.
    bool at_signal = false;
    for (const auto& tls : libsumo::Vehicle::getNextTLS(id)) {
      if (tls.dist < kQueueM && tls.state != 'G' && tls.state != 'g') at_signal = true;
      break;
    }
    if (at_signal) continue;
    libsumo::Vehicle::remove(id, libsumo::REMOVE_VAPORIZED);
    static_cache_.erase(id);
    ++traffic_removed_;
    removed = true;
    // SUMO does not list a removed vehicle as arrived: its replacement is added here.
    if (traffic_target_ > 0) add_traffic_vehicle();
  }
  if (removed) read_vehicles();
}

namespace {

// [rad] a SUMO angle further than this from its lane's direction is a junction chord.
constexpr double kChordRad = 0.35;

// [rad] direction of `lane`'s shape at arc length `pos_m` (counter-clockwise from +x).
double lane_heading_at(const LaneGeometry& lane, double pos_m) {
  const auto& sh = lane.shape;
  if (sh.size() < 2) return 0;
  double s = 0;
  for (std::size_t i = 0; i + 1 < sh.size(); ++i) {
    const double len = std::hypot(sh[i + 1].x - sh[i].x, sh[i + 1].y - sh[i].y);
    if (s + len >= pos_m || i + 2 == sh.size()) {
      return std::atan2(sh[i + 1].y - sh[i].y, sh[i + 1].x - sh[i].x);
    }
    s += len;
  }
  return 0;
}

}  // namespace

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
    double h = sumo_angle_to_heading(libsumo::Vehicle::getAngle(id));
    // Just past a junction of a network without internal lanes SUMO's angle is the chord from
    // the back, still at the end of the lane the vehicle left, to its front: across a large
    // junction that is a body lying diagonally over the corner (it clipped an ego waiting at
    // the stop line beside it). The car is then taken along the lane its front is on.
    const double lane_pos = libsumo::Vehicle::getLanePosition(id);
    if (lane_pos < s.length_m) {
      if (const LaneGeometry* lane = graph_->lane(libsumo::Vehicle::getLaneID(id))) {
        const double lane_h = lane_heading_at(*lane, lane_pos);
        if (std::abs(std::remainder(lane_h - h, 2 * M_PI)) > kChordRad) h = lane_h;
      }
    }
    VehicleState& v = vehicles_[n++];
    v.id = id;
    v.type = s.type;
    v.heading_rad = std::remainder(h, 2 * M_PI);
    // SUMO reports the front bumper; move back half a length to the centre.
    v.x = p.x - 0.5 * s.length_m * std::cos(h);
    v.y = p.y - 0.5 * s.length_m * std::sin(h);
    v.speed_mps = libsumo::Vehicle::getSpeed(id);
    if (v.speed_mps >= 0.1) {
      it->second.stopped_since_s = -1;
    } else if (it->second.stopped_since_s < 0) {
      it->second.stopped_since_s = time_s_;
    }
    v.length_m = s.length_m;
    v.width_m = s.width_m;
    v.height_m = s.height_m;
    v.rgba = s.rgba;
  }
  vehicles_.resize(n);
}

}  // namespace alvinn::drive
