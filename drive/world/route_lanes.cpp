#include "drive/world/route_lanes.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "drive/world/route_planner.h"

namespace alvinn::drive {
namespace {

constexpr double kMatchTolM = 1.5;  // [m] a lane end this close to the path is on it

// The lane of `lanes` whose point (first or last of its shape) lies closest to the path near
// `hint`; nullptr when none is within kMatchTolM. `proj` gets that point's projection.
const LaneGeometry* match_lane(const std::vector<const LaneGeometry*>& lanes, bool at_end,
                               const Path& path, const PathProjection& hint, double window_m,
                               PathProjection& proj) {
  const LaneGeometry* best = nullptr;
  double best_d = kMatchTolM;
  for (const LaneGeometry* l : lanes) {
    if (l->shape.empty()) continue;
    const Vec2 p = at_end ? l->shape.back() : l->shape.front();
    const PathProjection r = path.project_near(p, hint, window_m);
    const double d = std::hypot(p.x - r.point.x, p.y - r.point.y);
    if (d < best_d) {
      best_d = d;
      best = l;
      proj = r;
    }
  }
  return best;
}

}  // namespace

RouteLanes::RouteLanes(const RoadGraph& graph, const std::vector<std::string>& route,
                       const Path& path) {
  if (path.empty()) return;
  PathProjection hint = path.project(path.points().front());
  bool chained = false;  // the last span matched is the edge before this one
  for (const std::string& edge : route) {
    const auto& lanes = graph.lanes(edge);
    if (lanes.empty()) {
      chained = false;
      continue;
    }
    const double window = graph.length_m(edge) + 60.0;
    PathProjection p_begin, p_end;
    const LaneGeometry* entry = match_lane(lanes, false, path, hint, window, p_begin);
    const LaneGeometry* exit = entry ? match_lane(lanes, true, path, p_begin, window, p_end)
                                     : nullptr;
    if (!entry || !exit || p_end.s_m < p_begin.s_m) {
      chained = false;
      continue;
    }
    if (chained) {
      const RouteEdgeSpan& prev = spans_.back();
      const double s_exit = std::max(p_begin.s_m, prev.s_end_m);
      const double turn =
          wrap_angle(path.heading_at(s_exit + 1.0) - path.heading_at(prev.s_end_m - 1.0));
      crossings_.push_back({prev.exit_lane->id, entry->id, prev.s_end_m, s_exit, turn});
    }
    spans_.push_back({edge, entry, exit, p_begin.s_m, p_end.s_m});
    chained = true;
    hint = p_end;
  }
}

std::size_t RouteLanes::next_crossing(double s) const {
  const auto it = std::lower_bound(
      crossings_.begin(), crossings_.end(), s,
      [](const RouteCrossing& c, double v) { return c.s_stop_m < v; });
  return static_cast<std::size_t>(it - crossings_.begin());
}

double RouteLanes::speed_limit_at(double s) const {
  if (spans_.empty()) return std::numeric_limits<double>::infinity();
  // The first span that ends at or after s.
  const auto it = std::lower_bound(spans_.begin(), spans_.end(), s,
                                   [](const RouteEdgeSpan& e, double v) { return e.s_end_m < v; });
  if (it == spans_.end()) return spans_.back().exit_lane->speed_limit_mps;
  const double here = std::min(it->entry_lane->speed_limit_mps, it->exit_lane->speed_limit_mps);
  if (s >= it->s_begin_m || it == spans_.begin()) return here;
  // Between two edges: inside the junction.
  const auto before = std::prev(it);
  return std::min(here, before->exit_lane->speed_limit_mps);
}

void RouteLanes::limit_changes(double s0, double s1, std::vector<LimitChange>& out) const {
  out.clear();
  double last = speed_limit_at(s0);
  // The limit changes only where a junction begins (the previous span's end) or ends (a
  // span's start); the spans are in path order, so these points come in order.
  double prev_end = -std::numeric_limits<double>::infinity();
  for (const RouteEdgeSpan& e : spans_) {
    if (e.s_end_m <= s0) {
      prev_end = e.s_end_m;
      continue;
    }
    if (prev_end > s1) break;
    for (const double s : {prev_end + 1e-6, e.s_begin_m + 1e-6}) {
      if (s <= s0 || s > s1) continue;
      const double v = speed_limit_at(s);
      if (v != last) out.push_back({s, v});
      last = v;
    }
    prev_end = e.s_end_m;
  }
}

}  // namespace alvinn::drive
