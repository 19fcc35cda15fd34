// Lane choice and the route's centre line: which lane each edge is driven on, the lane
// changes between them and the curves across junctions (route_planner.h).
#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "drive/world/lane_choice.h"
#include "drive/world/route_planner.h"

namespace alvinn::drive {
namespace route_detail {

double lane_heading(const LaneGeometry& l, bool at_end) {
  const auto& s = l.shape;
  if (s.size() < 2) return 0;
  const Vec2 a = at_end ? s[s.size() - 2] : s[0];
  const Vec2 b = at_end ? s[s.size() - 1] : s[1];
  return std::atan2(b.y - a.y, b.x - a.x);
}

double turn_between(const LaneGeometry& from, const LaneGeometry& to) {
  return wrap_angle(lane_heading(to, false) - lane_heading(from, true));
}

const LaneGeometry* nearest_lane(const std::vector<const LaneGeometry*>& lanes, int want, int tie) {
  const LaneGeometry* best = nullptr;
  for (const LaneGeometry* l : lanes) {
    if (best == nullptr) {
      best = l;
      continue;
    }
    const int d = std::abs(l->index - want), bd = std::abs(best->index - want);
    if (d < bd || (d == bd && std::abs(l->index - tie) < std::abs(best->index - tie))) best = l;
  }
  return best;
}

const LaneGeometry* entry_lane_from(const RoadGraph& g, const LaneGeometry& exit,
                                    const std::string& next, int want) {
  std::vector<const LaneGeometry*> reached;
  for (const LaneLink& k : exit.links) {
    const LaneGeometry* t = g.lane(k.lane_id);
    if (t != nullptr && t->edge_id == next) reached.push_back(t);
  }
  std::sort(reached.begin(), reached.end(),
            [](const LaneGeometry* a, const LaneGeometry* b) { return a->index < b->index; });
  return nearest_lane(reached, want, want);
}

const LaneGeometry* exit_lane_to(const RoadGraph& g, const std::string& edge,
                                 const std::string& next, const LaneGeometry* entry, int want) {
  const LaneGeometry* l = nearest_lane(g.lanes_to(edge, next), want, entry->index);
  return l != nullptr ? l : entry;
}

const LaneGeometry* first_lane(const RoadGraph& g, const std::string& edge, int want) {
  return nearest_lane(g.lanes(edge), want, want);
}

}  // namespace route_detail

using route_detail::entry_lane_from;
using route_detail::exit_lane_to;
using route_detail::first_lane;
using route_detail::lane_heading;
using route_detail::turn_between;

std::vector<RouteLeg> plan_lanes(const RoadGraph& g, const std::vector<std::string>& route,
                                 int lane) {
  std::vector<RouteLeg> legs(route.size());
  for (std::size_t i = 0; i < route.size(); ++i) {
    RouteLeg& leg = legs[i];
    leg.edge = route[i];
    if (i == 0) leg.entry_lane = first_lane(g, route[0], lane);
    ALVINN_CHECK(leg.entry_lane != nullptr);
    if (i + 1 == route.size()) {
      leg.exit_lane = leg.entry_lane;
      break;
    }
    leg.exit_lane = exit_lane_to(g, route[i], route[i + 1], leg.entry_lane, lane);
    const LaneGeometry* in = entry_lane_from(g, *leg.exit_lane, route[i + 1], lane);
    legs[i + 1].entry_lane = in != nullptr ? in : first_lane(g, route[i + 1], lane);
    leg.turn_rad = turn_between(*leg.exit_lane, *legs[i + 1].entry_lane);
  }
  return legs;
}

namespace {

// Builds a polyline point by point, with the arc length Path will give each point (points
// closer than Path's duplicate distance are dropped here already, so the two agree).
struct PolylineBuilder {
  std::vector<Vec2> points;
  std::vector<double> widths;
  double s_m = 0;

  void add(Vec2 p, double width_m) {
    if (!points.empty()) {
      const double d = std::hypot(p.x - points.back().x, p.y - points.back().y);
      if (d < 1e-3) return;
      s_m += d;
    }
    points.push_back(p);
    widths.push_back(width_m);
  }
};

// Cumulative arc length of a lane shape's vertices.
std::vector<double> arc_lengths(const std::vector<Vec2>& shape) {
  std::vector<double> s(shape.size(), 0.0);
  for (std::size_t i = 1; i < shape.size(); ++i)
    s[i] = s[i - 1] + std::hypot(shape[i].x - shape[i - 1].x, shape[i].y - shape[i - 1].y);
  return s;
}

Vec2 point_on(const std::vector<Vec2>& shape, const std::vector<double>& arc, double u) {
  if (shape.size() == 1 || u <= 0) return shape.front();
  if (u >= arc.back()) return shape.back();
  const std::size_t i =
      static_cast<std::size_t>(std::upper_bound(arc.begin(), arc.end(), u) - arc.begin() - 1);
  const double len = arc[i + 1] - arc[i];
  const double t = len > 0 ? (u - arc[i]) / len : 0.0;
  return {shape[i].x + t * (shape[i + 1].x - shape[i].x),
          shape[i].y + t * (shape[i + 1].y - shape[i].y)};
}

// The curve across a junction from `p0` (heading h0) to `p3` (heading h1): a cubic Bezier
// whose handles make it a circular arc for a plain turn and a straight line straight on.
// Adds the inner points only (about one per metre).
void add_crossing(PolylineBuilder& b, Vec2 p0, double h0, Vec2 p3, double h1, double width_m) {
  const double chord = std::hypot(p3.x - p0.x, p3.y - p0.y);
  const double theta = std::abs(wrap_angle(h1 - h0));
  const double handle =
      theta < 0.05 ? chord / 3.0
                   : (4.0 / 3.0) * std::tan(theta / 4.0) * chord / (2.0 * std::sin(theta / 2.0));
  const Vec2 p1 = {p0.x + handle * std::cos(h0), p0.y + handle * std::sin(h0)};
  const Vec2 p2 = {p3.x - handle * std::cos(h1), p3.y - handle * std::sin(h1)};
  const int n = std::max(2, static_cast<int>(std::ceil(chord / 1.0)));
  for (int k = 1; k < n; ++k) {
    const double t = static_cast<double>(k) / n, u = 1 - t;
    const double a = u * u * u, bb = 3 * u * u * t, c = 3 * u * t * t, d = t * t * t;
    b.add({a * p0.x + bb * p1.x + c * p2.x + d * p3.x, a * p0.y + bb * p1.y + c * p2.y + d * p3.y},
          width_m);
  }
}

// Gaps between consecutive lanes shorter than this are joined straight, as lanes that meet
// end to end (the hand-built tracks) always were.
constexpr double kJoinGapM = 1.0;

}  // namespace

RoutePath route_path_with_lanes(const RoadGraph& g, const std::vector<std::string>& route, int lane,
                                const LaneChangeOptions& options) {
  RoutePath out;
  out.legs = plan_lanes(g, route, lane);
  PolylineBuilder b;
  for (std::size_t i = 0; i < out.legs.size(); ++i) {
    RouteLeg& leg = out.legs[i];
    const LaneGeometry& a = *leg.entry_lane;
    const LaneGeometry& z = *leg.exit_lane;
    ALVINN_CHECK(!a.shape.empty() && !z.shape.empty());
    if (i > 0) {
      const LaneGeometry& prev = *out.legs[i - 1].exit_lane;
      const Vec2 p0 = b.points.back(), p3 = a.shape.front();
      if (std::hypot(p3.x - p0.x, p3.y - p0.y) > kJoinGapM) {
        add_crossing(b, p0, lane_heading(prev, true), p3, lane_heading(a, false),
                     std::min(prev.width_m, a.width_m));
      }
    }
    b.add(a.shape.front(), a.width_m);
    leg.s_begin_m = b.s_m;
    if (&a == &z) {
      for (const Vec2& p : a.shape) b.add(p, a.width_m);
    } else {
      // A lane change: on the entry lane, then a smooth blend (smoothstep of the lateral
      // shift) onto the exit lane, finished before the junction; lanes of one edge run side
      // by side, so points at the same fraction of their lengths face each other.
      const std::vector<double> arc_a = arc_lengths(a.shape), arc_z = arc_lengths(z.shape);
      const double la = arc_a.back(), lz = arc_z.back();
      const int lanes_crossed = std::max(1, std::abs(z.index - a.index));
      double c1 = la - std::min(options.end_before_m, 0.3 * la);
      double c0 = std::max(0.0, c1 - options.length_m * lanes_crossed);
      if (c1 - c0 < options.min_length_m) c1 = std::min(la, c0 + options.min_length_m);
      const double fz = la > 0 ? lz / la : 1.0;
      for (std::size_t k = 0; k < a.shape.size() && arc_a[k] < c0; ++k)
        b.add(a.shape[k], a.width_m);
      const int steps = std::max(2, static_cast<int>(std::ceil((c1 - c0) / 1.0)));
      const double w = std::min(a.width_m, z.width_m);
      for (int k = 0; k <= steps; ++k) {
        const double u = c0 + (c1 - c0) * k / steps;
        const double t = static_cast<double>(k) / steps;
        const double blend = t * t * (3 - 2 * t);
        const Vec2 pa = point_on(a.shape, arc_a, u), pz = point_on(z.shape, arc_z, u * fz);
        b.add({pa.x + blend * (pz.x - pa.x), pa.y + blend * (pz.y - pa.y)}, w);
        if (k == 0) leg.change_begin_m = b.s_m;
      }
      leg.change_end_m = b.s_m;
      for (std::size_t k = 0; k < z.shape.size(); ++k)
        if (arc_z[k] > c1 * fz) b.add(z.shape[k], z.width_m);
    }
    leg.s_end_m = b.s_m;
  }
  out.path = Path(std::move(b.points), std::move(b.widths));
  return out;
}

Path route_path(const RoadGraph& g, const std::vector<std::string>& route, int lane) {
  return route_path_with_lanes(g, route, lane).path;
}

}  // namespace alvinn::drive
