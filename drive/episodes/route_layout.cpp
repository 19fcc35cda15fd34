#include "drive/episodes/route_layout.h"

#include <algorithm>
#include <cmath>

namespace alvinn::drive {

RouteLayout route_layout(const RoadGraph& g, const std::vector<std::string>& route,
                         const Path& path) {
  RouteLayout out;
  if (path.empty()) return out;
  // Projections walk forward along the path (a looped route passes the same places again).
  PathProjection hint = path.project(path.points().front());
  for (const std::string& edge : route) {
    const auto& lanes = g.lanes(edge);
    if (lanes.empty()) continue;
    const LaneGeometry* best = nullptr;
    double best_err = 1e18;
    PathProjection best_a, best_b;
    for (const LaneGeometry* l : lanes) {
      if (l->shape.size() < 2) continue;
      const double window = l->length_m + 80.0;
      const PathProjection a = path.project_near(l->shape.front(), hint, window);
      const PathProjection b = path.project_near(l->shape.back(), a, window);
      const double err = std::max(std::abs(a.lateral_m), std::abs(b.lateral_m));
      if (err < best_err) {
        best_err = err;
        best = l;
        best_a = a;
        best_b = b;
      }
    }
    if (!best) continue;
    out.legs.push_back({edge, best->id, best->index, static_cast<int>(lanes.size()), best_a.s_m,
                        best_b.s_m});
    hint = best_b;
  }
  for (std::size_t i = 0; i + 1 < out.legs.size(); ++i) {
    const RouteLeg& a = out.legs[i];
    const RouteLeg& b = out.legs[i + 1];
    JunctionCrossing c;
    c.from_lane = a.lane;
    c.s_stop_m = a.s_end_m;
    c.s_exit_m = std::max(b.s_begin_m, a.s_end_m);
    c.turn_rad = wrap_angle(path.heading_at(c.s_exit_m + 5.0) - path.heading_at(c.s_stop_m - 5.0));
    // The connection into the next edge: to the lane the path takes when there is one, else
    // to any lane of that edge (the path changes lane across the junction).
    const auto& next = g.lanes(b.edge);
    const LaneGeometry* from = nullptr;
    for (const LaneGeometry* l : g.lanes(a.edge)) from = l->id == a.lane ? l : from;
    if (from) {
      for (const LaneLink& k : from->links) {
        const bool on_next = std::any_of(next.begin(), next.end(),
                                         [&](const LaneGeometry* n) { return n->id == k.lane_id; });
        if (!on_next) continue;
        if (c.to_lane.empty() || k.lane_id == b.lane) c.to_lane = k.lane_id;
      }
    }
    out.crossings.push_back(std::move(c));
  }
  return out;
}

}  // namespace alvinn::drive
