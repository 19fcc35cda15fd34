#include "drive/world/route_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <set>
#include <unordered_set>

#include "common/error.h"
#include "common/problems.h"
#include "drive/world/lane_choice.h"
#include "drive/world/scenario.h"

namespace alvinn::drive {
namespace {

using route_detail::entry_lane_from;
using route_detail::exit_lane_to;
using route_detail::first_lane;
using route_detail::lane_heading;
using route_detail::turn_between;

const std::vector<const LaneGeometry*> kNoLanes;

// " (or closed to a CLASS)": the words an edge the graph lacks needs when the graph has
// left lanes out for the vehicle class.
std::string class_note(const RoadGraph& g, const std::string& edge) {
  const std::string allowed = g.classes_of_closed_edge(edge);
  if (!allowed.empty()) {
    return " for vehicle class '" + g.vehicle_class() + "': its lanes allow only " + allowed;
  }
  return " (or none of its lanes is open to vehicle class '" + g.vehicle_class() + "')";
}

// Picks an index with probability proportional to `weights` (all >= 0, some > 0).
std::size_t weighted_pick(const std::vector<double>& weights, std::mt19937_64& rng) {
  double total = 0;
  for (double w : weights) total += w;
  double x = std::uniform_real_distribution<double>(0, total)(rng);
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (x < weights[i]) return i;
    x -= weights[i];
  }
  return weights.size() - 1;
}

}  // namespace

bool lane_allows(const LaneGeometry& lane, const std::string& vclass) {
  return lane.allowed.empty() ||
         std::find(lane.allowed.begin(), lane.allowed.end(), vclass) != lane.allowed.end();
}

RoadGraph::RoadGraph(const RoadNetwork& net, const std::string& vehicle_class)
    : vclass_(vehicle_class) {
  for (const LaneGeometry& l : net.lanes) {
    if (l.internal) continue;
    if (!lane_allows(l, vclass_)) {
      auto& classes = closed_[l.edge_id];
      for (const auto& c : l.allowed)
        if (std::find(classes.begin(), classes.end(), c) == classes.end()) classes.push_back(c);
      continue;
    }
    lane_by_id_[l.id] = &l;
    Edge& e = edges_[l.edge_id];
    if (static_cast<int>(e.lanes.size()) <= l.index) e.lanes.resize(l.index + 1, nullptr);
    e.lanes[l.index] = &l;
  }
  for (auto& [id, e] : edges_) {
    std::erase(e.lanes, nullptr);
    ids_.push_back(id);
  }
  std::sort(ids_.begin(), ids_.end());
}

std::string RoadGraph::classes_of_closed_edge(const std::string& edge) const {
  const auto it = closed_.find(edge);
  if (it == closed_.end() || has_edge(edge)) return "";
  std::string text;
  for (const auto& c : it->second) text += (text.empty() ? "" : ", ") + c;
  return text;
}

const LaneGeometry* RoadGraph::lane(const std::string& lane_id) const {
  const auto it = lane_by_id_.find(lane_id);
  return it == lane_by_id_.end() ? nullptr : it->second;
}

std::vector<const LaneGeometry*> RoadGraph::lanes_to(const std::string& from,
                                                     const std::string& to) const {
  std::vector<const LaneGeometry*> out;
  for (const LaneGeometry* l : lanes(from)) {
    for (const LaneLink& k : l->links) {
      const LaneGeometry* t = lane(k.lane_id);
      if (t != nullptr && t->edge_id == to) {
        out.push_back(l);
        break;
      }
    }
  }
  return out;
}

const std::vector<const LaneGeometry*>& RoadGraph::lanes(const std::string& edge) const {
  const auto it = edges_.find(edge);
  return it == edges_.end() ? kNoLanes : it->second.lanes;
}

double RoadGraph::length_m(const std::string& edge) const {
  const auto& l = lanes(edge);
  return l.empty() ? 0.0 : l[0]->length_m;
}

std::vector<std::string> RoadGraph::successors(const std::string& edge,
                                               bool allow_turnaround) const {
  std::vector<std::string> out;
  for (const LaneGeometry* l : lanes(edge)) {
    for (const LaneLink& k : l->links) {
      if (k.turnaround && !allow_turnaround) continue;
      const auto it = lane_by_id_.find(k.lane_id);
      if (it == lane_by_id_.end()) continue;
      if (std::find(out.begin(), out.end(), it->second->edge_id) == out.end()) {
        out.push_back(it->second->edge_id);
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool RoadGraph::connected(const std::string& from, const std::string& to) const {
  const auto s = successors(from, true);
  return std::find(s.begin(), s.end(), to) != s.end();
}

std::vector<std::string> check_route(const RoadGraph& g, const std::vector<std::string>& route,
                                     bool loop) {
  std::vector<std::string> problems;
  for (const auto& e : route) {
    if (!g.has_edge(e))
      problems.push_back("ego route edge '" + e + "' does not exist in the network" +
                         class_note(g, e));
  }
  if (!problems.empty()) return problems;
  for (std::size_t i = 0; i + 1 < route.size(); ++i) {
    if (!g.connected(route[i], route[i + 1])) {
      problems.push_back("ego route: edge '" + route[i] + "' does not lead to '" + route[i + 1] +
                         "'");
    }
  }
  if (loop && !route.empty() && !g.connected(route.back(), route.front())) {
    problems.push_back("ego route: loop = true but '" + route.back() + "' does not lead back to '" +
                       route.front() + "'");
  }
  return problems;
}

std::vector<std::string> repeat_route(const RoadGraph& g, const std::vector<std::string>& route,
                                      bool loop, double min_length_m) {
  if (!loop || route.empty()) return route;
  double lap = 0;
  for (const auto& e : route) lap += g.length_m(e);
  if (lap <= 0) return route;
  std::vector<std::string> out;
  double len = 0;
  while (len < min_length_m) {
    out.insert(out.end(), route.begin(), route.end());
    len += lap;
  }
  out.insert(out.end(), route.begin(), route.end());  // a spare lap for the look-ahead
  return out;
}

std::vector<std::string> drive_on_from(const RoadGraph& g, const std::string& start,
                                       double min_length_m) {
  std::vector<std::string> route = {start};
  std::set<std::string> used = {start};
  double len = g.length_m(start);
  while (len < min_length_m && route.size() < 100000) {
    const auto next = g.successors(route.back(), false);
    if (next.empty()) break;
    const double h_end = lane_heading(*g.lanes(route.back())[0], true);
    // Straightest successor, unused edges first.
    std::string best;
    double best_cost = 1e9;
    for (const auto& n : next) {
      const double turn =
          std::abs(std::remainder(lane_heading(*g.lanes(n)[0], false) - h_end, 2 * M_PI));
      const double cost = turn + (used.count(n) ? 10.0 : 0.0);
      if (cost < best_cost) {
        best_cost = cost;
        best = n;
      }
    }
    route.push_back(best);
    used.insert(best);
    len += g.length_m(best);
  }
  return route;
}

std::vector<std::string> auto_route(const RoadGraph& g, double min_length_m) {
  std::vector<std::string> starts = g.edge_ids();
  std::stable_sort(starts.begin(), starts.end(),
                   [&](const auto& a, const auto& b) { return g.length_m(a) > g.length_m(b); });
  if (starts.size() > 20) starts.resize(20);
  std::vector<std::string> best;
  double best_len = -1;
  for (const auto& s : starts) {
    auto r = drive_on_from(g, s, min_length_m);
    double len = 0;
    for (const auto& e : r) len += g.length_m(e);
    if (len > best_len + 1e-6) {
      best_len = len;
      best = std::move(r);
    }
    if (best_len >= min_length_m) break;
  }
  return best;
}

std::vector<std::string> random_route(const RoadGraph& g, const std::string& start,
                                      std::mt19937_64& rng, double max_length_m, int max_edges) {
  std::vector<std::string> route = {start};
  double len = g.length_m(start);
  while (len < max_length_m && static_cast<int>(route.size()) < max_edges) {
    auto next = g.successors(route.back(), false);
    if (next.empty()) next = g.successors(route.back(), true);
    if (next.empty()) break;
    const auto& n = next[std::uniform_int_distribution<std::size_t>(0, next.size() - 1)(rng)];
    route.push_back(n);
    len += g.length_m(n);
  }
  return route;
}

std::vector<std::string> endless_core(const RoadGraph& g) {
  const std::vector<std::string>& ids = g.edge_ids();
  const int n = static_cast<int>(ids.size());
  std::unordered_map<std::string, int> index_of;
  for (int i = 0; i < n; ++i) index_of[ids[i]] = i;
  std::vector<std::vector<int>> succ(n);
  for (int i = 0; i < n; ++i) {
    for (const auto& s : g.successors(ids[i], false)) succ[i].push_back(index_of.at(s));
  }
  // Tarjan's strongly connected components, iteratively (a long road is a deep recursion).
  std::vector<int> idx(n, -1), low(n, 0), comp(n, -1);
  std::vector<char> on_stack(n, 0);
  std::vector<int> stack;
  int counter = 0, components = 0;
  struct Frame {
    int v;
    std::size_t next;
  };
  for (int root = 0; root < n; ++root) {
    if (idx[root] != -1) continue;
    std::vector<Frame> calls = {{root, 0}};
    idx[root] = low[root] = counter++;
    stack.push_back(root);
    on_stack[root] = 1;
    while (!calls.empty()) {
      const int v = calls.back().v;
      if (calls.back().next < succ[v].size()) {
        const int w = succ[v][calls.back().next++];
        if (idx[w] == -1) {
          idx[w] = low[w] = counter++;
          stack.push_back(w);
          on_stack[w] = 1;
          calls.push_back({w, 0});
        } else if (on_stack[w]) {
          low[v] = std::min(low[v], idx[w]);
        }
        continue;
      }
      calls.pop_back();
      if (!calls.empty()) low[calls.back().v] = std::min(low[calls.back().v], low[v]);
      if (low[v] == idx[v]) {
        int w;
        do {
          w = stack.back();
          stack.pop_back();
          on_stack[w] = 0;
          comp[w] = components;
        } while (w != v);
        ++components;
      }
    }
  }
  // The longest component that holds a cycle (more than one edge, or an edge onto itself).
  std::vector<double> length(components, 0.0);
  std::vector<int> size(components, 0);
  std::vector<char> self_loop(components, 0);
  for (int i = 0; i < n; ++i) {
    length[comp[i]] += g.length_m(ids[i]);
    ++size[comp[i]];
    for (int w : succ[i]) self_loop[comp[i]] |= (w == i);
  }
  int best = -1;
  for (int c = 0; c < components; ++c) {
    if (size[c] < 2 && !self_loop[c]) continue;
    if (best < 0 || length[c] > length[best] + 1e-9) best = c;
  }
  std::vector<std::string> out;
  for (int i = 0; i < n && best >= 0; ++i)
    if (comp[i] == best) out.push_back(ids[i]);
  return out;
}

namespace {

// The shortest route (by length, no U-turns) from `from` to the nearest edge for which
// `is_goal` holds, both included; empty when none is reachable.
template <class Goal>
std::vector<std::string> shortest_to(const RoadGraph& g, const std::string& from,
                                     const Goal& is_goal) {
  if (!g.has_edge(from)) return {};
  if (is_goal(from)) return {from};
  std::unordered_map<std::string, double> dist = {{from, 0.0}};
  std::unordered_map<std::string, std::string> prev;
  using Item = std::pair<double, std::string>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  queue.push({0.0, from});
  while (!queue.empty()) {
    const auto [d, e] = queue.top();
    queue.pop();
    if (d > dist[e]) continue;
    if (e != from && is_goal(e)) {
      std::vector<std::string> route = {e};
      for (std::string at = e; at != from;) {
        at = prev.at(at);
        route.push_back(at);
      }
      std::reverse(route.begin(), route.end());
      return route;
    }
    for (const auto& n : g.successors(e, false)) {
      const double nd = d + g.length_m(n);
      const auto it = dist.find(n);
      if (it == dist.end() || nd < it->second - 1e-9) {
        dist[n] = nd;
        prev[n] = e;
        queue.push({nd, n});
      }
    }
  }
  return {};
}

}  // namespace

std::vector<std::string> shortest_route(const RoadGraph& g, const std::string& from,
                                        const std::string& to) {
  if (!g.has_edge(to)) return {};
  return shortest_to(g, from, [&](const std::string& e) { return e == to; });
}

std::vector<std::string> turning_route(const RoadGraph& g, const std::string& start,
                                       double min_length_m, std::uint64_t seed, int lane) {
  const std::vector<std::string> core_list = endless_core(g);
  const std::unordered_set<std::string> core(core_list.begin(), core_list.end());
  std::vector<std::string> route =
      shortest_to(g, start, [&](const std::string& e) { return core.count(e) > 0; });
  if (route.empty()) return drive_on_from(g, start, min_length_m);

  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 0x5EEDull);
  std::unordered_map<std::string, int> used;
  double len = 0;
  const LaneGeometry* entry = first_lane(g, route[0], lane);
  for (std::size_t i = 0; i < route.size(); ++i) {
    len += g.length_m(route[i]);
    ++used[route[i]];
    if (i + 1 < route.size()) {
      const LaneGeometry* exit = exit_lane_to(g, route[i], route[i + 1], entry, lane);
      const LaneGeometry* next = entry_lane_from(g, *exit, route[i + 1], lane);
      entry = next != nullptr ? next : first_lane(g, route[i + 1], lane);
    }
  }
  const LaneChangeOptions lc;
  std::vector<std::string> next;
  std::vector<double> weights;
  while (len < min_length_m && route.size() < 100000) {
    const std::string cur = route.back();
    next.clear();
    for (auto& n : g.successors(cur, false))
      if (core.count(n)) next.push_back(std::move(n));
    ALVINN_CHECK(!next.empty());  // every edge of the core leads on inside it
    weights.clear();
    for (const auto& n : next) {
      // Roads not driven yet first; any turn, left, right or straight, alike.
      double w = 1.0 / (1.0 + 4.0 * used[n]);
      // A turn that needs more lane changes than the edge has room for, or a turn back
      // almost onto the road it came from, only when nothing else is left.
      const LaneGeometry* exit = exit_lane_to(g, cur, n, entry, lane);
      const int changes = std::abs(exit->index - entry->index);
      if (changes > 0 && g.length_m(cur) < changes * lc.min_length_m + 0.3 * lc.end_before_m)
        w *= 0.02;
      const LaneGeometry* in = entry_lane_from(g, *exit, n, lane);
      if (in != nullptr && std::abs(turn_between(*exit, *in)) > 2.6) w *= 0.02;
      weights.push_back(w);
    }
    const std::string& pick = next[weighted_pick(weights, rng)];
    const LaneGeometry* exit = exit_lane_to(g, cur, pick, entry, lane);
    const LaneGeometry* in = entry_lane_from(g, *exit, pick, lane);
    entry = in != nullptr ? in : first_lane(g, pick, lane);
    route.push_back(pick);
    ++used[pick];
    len += g.length_m(pick);
  }
  return route;
}

std::vector<std::string> auto_turning_route(const RoadGraph& g, double min_length_m,
                                            std::uint64_t seed, int lane) {
  const std::vector<std::string> core = endless_core(g);
  if (core.empty()) return auto_route(g, min_length_m);
  // Start on a longer edge with the driver's lane, so the first junction is not at once.
  std::vector<std::string> starts;
  std::vector<double> weights;
  for (int pass = 0; pass < 3 && starts.empty(); ++pass) {
    for (const auto& e : core) {
      const bool long_enough = pass >= 1 || g.length_m(e) >= 50.0;
      const bool has_lane = pass >= 2 || static_cast<int>(g.lanes(e).size()) > lane;
      if (long_enough && has_lane) {
        starts.push_back(e);
        weights.push_back(g.length_m(e));
      }
    }
  }
  std::mt19937_64 rng(seed * 0xD1B54A32D192ED03ull + 0x57A27ull);
  return turning_route(g, starts[weighted_pick(weights, rng)], min_length_m, seed, lane);
}

std::vector<std::string> plan_ego_route(const RoadGraph& g, const Scenario& s, double min_length_m,
                                        std::uint64_t seed) {
  const std::string& source = s.source_file.empty() ? s.name : s.source_file;
  if (!s.ego_route.empty()) {
    Problems problems;
    problems.add_all(check_route(g, s.ego_route, s.ego_loop));
    problems.throw_if_any(source);
    return repeat_route(g, s.ego_route, s.ego_loop, min_length_m);
  }
  if (!s.ego_start_edge.empty()) {
    Problems problems;
    problems.need(g.has_edge(s.ego_start_edge), "ego start edge '" + s.ego_start_edge +
                                                    "' does not exist in the network" +
                                                    class_note(g, s.ego_start_edge));
    problems.need(s.ego_destination.empty() || g.has_edge(s.ego_destination),
                  "ego destination edge '" + s.ego_destination + "' does not exist in the network" +
                      class_note(g, s.ego_destination));
    problems.throw_if_any(source);
    if (s.ego_destination.empty())
      return turning_route(g, s.ego_start_edge, min_length_m, seed, s.ego_lane);
    std::vector<std::string> route = shortest_route(g, s.ego_start_edge, s.ego_destination);
    if (route.empty()) {
      throw Error(source, "no route from edge '" + s.ego_start_edge + "' to edge '" +
                              s.ego_destination + "' in the network for vehicle class '" +
                              g.vehicle_class() + "' (without U-turns)");
    }
    return route;
  }
  std::vector<std::string> route = auto_turning_route(g, min_length_m, seed, s.ego_lane);
  if (route.empty()) throw Error(source, "the network has no drivable edge for the ego");
  return route;
}

Replan replan_route(const RoadGraph& g, const std::vector<std::string>& route, std::size_t passed,
                    const std::string& from, double min_length_m) {
  Replan r;
  if (!g.has_edge(from)) return r;
  if (!route.empty()) {
    r.route = shortest_route(g, from, route.back());
    if (!r.route.empty()) {
      r.kind = Replan::Kind::kDestination;
      return r;
    }
    // The first edge of the rest of the route that the car can reach, nearest by driving.
    std::unordered_map<std::string, std::size_t> later;
    for (std::size_t i = std::min(passed + 1, route.size()); i < route.size(); ++i) {
      later.emplace(route[i], i);
    }
    r.route = shortest_to(g, from, [&](const std::string& e) { return later.count(e) > 0; });
    if (!r.route.empty()) {
      const std::size_t at = later.at(r.route.back());
      r.route.insert(r.route.end(), route.begin() + static_cast<std::ptrdiff_t>(at) + 1,
                     route.end());
      r.kind = Replan::Kind::kRejoin;
      return r;
    }
  }
  r.route = drive_on_from(g, from, min_length_m);
  r.kind = Replan::Kind::kDriveOn;
  return r;
}

const LaneGeometry* lane_at(const RoadNetwork& net, Vec2 p, double heading_rad, double margin_m) {
  const LaneGeometry* best = nullptr;
  double best_d = std::numeric_limits<double>::infinity();
  for (const LaneGeometry& lane : net.lanes) {
    for (std::size_t i = 1; i < lane.shape.size(); ++i) {
      const Vec2 a = lane.shape[i - 1], b = lane.shape[i];
      const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
      if (len2 < 1e-12) continue;
      const double t = std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0);
      const double d = std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
      if (d >= best_d || d > 0.5 * lane.width_m + margin_m) continue;
      if (std::abs(wrap_angle(std::atan2(dy, dx) - heading_rad)) > M_PI / 3) continue;
      best_d = d;
      best = &lane;
    }
  }
  return best;
}

const LaneGeometry* lane_ahead(const RoadGraph& g, const RoadNetwork& net,
                               const LaneGeometry& lane) {
  if (!lane.internal) return g.has_edge(lane.edge_id) ? &lane : nullptr;
  const LaneGeometry* at = &lane;
  for (int hop = 0; hop < 4 && at != nullptr; ++hop) {
    const LaneGeometry* next = nullptr;
    for (const LaneLink& link : at->links) {
      for (const LaneGeometry& l : net.lanes) {
        if (l.id != link.lane_id) continue;
        if (!l.internal) return g.has_edge(l.edge_id) ? &l : nullptr;
        if (next == nullptr) next = &l;
      }
    }
    at = next;
  }
  return nullptr;
}

}  // namespace alvinn::drive
