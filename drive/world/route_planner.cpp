#include "drive/world/route_planner.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "common/error.h"

namespace alvinn::drive {
namespace {

const std::vector<const LaneGeometry*> kNoLanes;

double lane_heading(const LaneGeometry& l, bool at_end) {
  const auto& s = l.shape;
  if (s.size() < 2) return 0;
  const Vec2 a = at_end ? s[s.size() - 2] : s[0];
  const Vec2 b = at_end ? s[s.size() - 1] : s[1];
  return std::atan2(b.y - a.y, b.x - a.x);
}

}  // namespace

RoadGraph::RoadGraph(const RoadNetwork& net) {
  for (const LaneGeometry& l : net.lanes) {
    if (l.internal) continue;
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
      problems.push_back("ego route edge '" + e + "' does not exist in the network");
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

Path route_path(const RoadGraph& g, const std::vector<std::string>& route, int lane) {
  std::vector<Vec2> pts;
  std::vector<double> widths;
  for (std::size_t i = 0; i < route.size(); ++i) {
    const auto& lanes = g.lanes(route[i]);
    ALVINN_CHECK(!lanes.empty());
    const int want = std::clamp(lane, 0, static_cast<int>(lanes.size()) - 1);
    const LaneGeometry* chosen = lanes[want];
    if (i + 1 < route.size()) {
      // Prefer the wanted lane; otherwise the nearest lane that leads to the next edge.
      int best_d = 1 << 30;
      for (const LaneGeometry* l : lanes) {
        bool leads = false;
        for (const LaneLink& k : l->links) {
          for (const LaneGeometry* nl : g.lanes(route[i + 1])) leads = leads || nl->id == k.lane_id;
        }
        const int d = std::abs(l->index - want);
        if (leads && d < best_d) {
          best_d = d;
          chosen = l;
        }
      }
    }
    for (const Vec2& p : chosen->shape) {
      pts.push_back(p);
      widths.push_back(chosen->width_m);
    }
  }
  return Path(std::move(pts), std::move(widths));
}

}  // namespace alvinn::drive
