// Lane choice and the route's centre line: which lane each edge is driven on, the lane
// changes between them and the curves across junctions (route_planner.h).
#include <algorithm>
#include <cmath>
#include <limits>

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

namespace {

// Junction turns and lane-shape corners tighter than this radius are widened where the lanes
// leave room: a car turns no tighter than 5 m (VehicleParams::max_curvature_per_m) and
// lags behind a curvature it must first steer into, so the expert tracks ~8 m within 0.5 m
// but leaves a 4 m turn (a right turn across a small junction) by more than 1 m.
constexpr double kMinTurnRadiusM = 7.0;
// A turn that cannot be widened to this radius [m] is not driven from that lane when another
// lane to the same edge allows it (a right turn at a netgenerate grid's corner: 1.6 m from the
// inner lane, 4.8 m from the outer one).
constexpr double kDrivableRadiusM = 5.5;
// [m] how far a widened junction turn may leave the lanes' centre lines before the stop line
// and after the junction (half the room between a car and a 3.2 m lane's edges).
constexpr double kMaxCutM = 0.6;

// A junction turn between two lanes' lines: from the lane end p0 (heading h0) to the next
// lane's start p3 (heading h1), the lines meet d0 after p0 and d1 before p3.
struct TurnGeometry {
  bool turn = false;  // false: nearly straight, a U-turn, or lines that do not meet ahead
  double d0 = 0, d1 = 0, tan_half = 0;
  double natural_radius() const { return std::min(d0, d1) / tan_half; }
};

TurnGeometry turn_geometry(Vec2 p0, double h0, Vec2 p3, double h1) {
  TurnGeometry t;
  const double theta = std::abs(wrap_angle(h1 - h0));
  if (theta < 0.2 || theta > 2.8) return t;
  // The lane lines meet at p0 + d0 u0 = p3 - d1 u1.
  const double u0x = std::cos(h0), u0y = std::sin(h0), u1x = std::cos(h1), u1y = std::sin(h1);
  const double det = -u0x * u1y + u0y * u1x;
  if (std::abs(det) < 1e-6) return t;
  const double rx = p3.x - p0.x, ry = p3.y - p0.y;
  t.d0 = (-rx * u1y + ry * u1x) / det;
  t.d1 = (u0y * rx - u0x * ry) / det;
  t.tan_half = std::tan(theta / 2);
  t.turn = t.d0 > 0 && t.d1 > 0;
  return t;
}

// The widest arc radius [m], at most kMinTurnRadiusM and at least the natural one, tangent to
// both lines, that begins at most `room_back_m` before p0, ends at most `room_ahead_m` after
// p3 and stays within kMaxCutM of the lane lines there (t.turn must hold).
double widest_radius(const TurnGeometry& t, double room_back_m, double room_ahead_m) {
  const double r_natural = t.natural_radius();
  if (r_natural >= kMinTurnRadiusM) return r_natural;
  // The arc leaves a lane line `e` before its end by r - sqrt(r^2 - e^2); a larger radius
  // begins earlier and leaves it further, so the widest allowed radius is found by bisection.
  auto fits = [&](double r) {
    const double back = r * t.tan_half - t.d0, ahead = r * t.tan_half - t.d1;
    auto cut = [r](double e) { return e <= 0 ? 0.0 : r - std::sqrt(std::max(0.0, r * r - e * e)); };
    return back <= std::max(0.0, room_back_m) && ahead <= std::max(0.0, room_ahead_m) &&
           cut(back) <= kMaxCutM && cut(ahead) <= kMaxCutM;
  };
  double lo = r_natural, hi = kMinTurnRadiusM;
  if (fits(hi)) return hi;
  for (int k = 0; k < 40; ++k) {
    const double mid = 0.5 * (lo + hi);
    (fits(mid) ? lo : hi) = mid;
  }
  return lo;
}

// The widest radius [m] a turn from lane `from` onto lane `to` can be driven on (+inf when it
// is no junction turn), with room enough on both lanes.
double lane_turn_radius(const LaneGeometry& from, const LaneGeometry& to) {
  if (from.shape.size() < 2 || to.shape.size() < 2) return std::numeric_limits<double>::infinity();
  const TurnGeometry t = turn_geometry(from.shape.back(), route_detail::lane_heading(from, true),
                                       to.shape.front(), route_detail::lane_heading(to, false));
  if (!t.turn) return std::numeric_limits<double>::infinity();
  return widest_radius(t, 1e9, 1e9);
}

}  // namespace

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
    // A turn too tight from this lane: from another lane to the same edge, when one allows
    // it (the nearest such lane; a driver swings wide where the road leaves room).
    if (in != nullptr && lane_turn_radius(*leg.exit_lane, *in) < kDrivableRadiusM) {
      const LaneGeometry* best = nullptr;
      const LaneGeometry* best_in = nullptr;
      for (const LaneGeometry* l : g.lanes_to(route[i], route[i + 1])) {
        const LaneGeometry* t = entry_lane_from(g, *l, route[i + 1], lane);
        if (t == nullptr || lane_turn_radius(*l, *t) < kDrivableRadiusM) continue;
        if (best == nullptr ||
            std::abs(l->index - leg.exit_lane->index) < std::abs(best->index - leg.exit_lane->index)) {
          best = l;
          best_in = t;
        }
      }
      if (best != nullptr) {
        leg.exit_lane = best;
        in = best_in;
      }
    }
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

// A lane-shape vertex that turns by more than this [rad] is a corner (netconvert joins two
// OSM ways that meet at a right angle into one edge with a sharp bend); smooth shapes turn by
// a few hundredths of a radian per vertex and are left exactly as they are.
constexpr double kCornerRad = 0.3;

// The lane shape with its corners rounded: each vertex turning by more than kCornerRad is
// replaced by a circular arc of radius kMinTurnRadiusM tangent to both segments (smaller
// when the segments are short: at most 45 % of each is used).
std::vector<Vec2> rounded_shape(const std::vector<Vec2>& shape) {
  if (shape.size() < 3) return shape;
  std::vector<Vec2> out{shape.front()};
  for (std::size_t i = 1; i + 1 < shape.size(); ++i) {
    const Vec2 a = shape[i - 1], v = shape[i], c = shape[i + 1];
    const double la = std::hypot(v.x - a.x, v.y - a.y), lc = std::hypot(c.x - v.x, c.y - v.y);
    const double h0 = std::atan2(v.y - a.y, v.x - a.x), h1 = std::atan2(c.y - v.y, c.x - v.x);
    const double turn = wrap_angle(h1 - h0), theta = std::abs(turn);
    if (theta <= kCornerRad || theta > 3.0 || la < 1e-3 || lc < 1e-3) {
      out.push_back(v);
      continue;
    }
    const double t = std::min(kMinTurnRadiusM * std::tan(theta / 2), 0.45 * std::min(la, lc));
    const double r = t / std::tan(theta / 2);
    const Vec2 p0 = {v.x - t * std::cos(h0), v.y - t * std::sin(h0)};
    out.push_back(p0);
    // Arc from p0 around the centre on the inner side, in steps of about 1 m.
    const double side = turn > 0 ? 1.0 : -1.0;
    const Vec2 centre = {p0.x - side * r * std::sin(h0), p0.y + side * r * std::cos(h0)};
    const int n = std::max(2, static_cast<int>(std::ceil(r * theta / 1.0)));
    for (int k = 1; k <= n; ++k) {
      const double h = h0 + turn * k / n;
      out.push_back({centre.x + side * r * std::sin(h), centre.y - side * r * std::cos(h)});
    }
  }
  out.push_back(shape.back());
  return out;
}

// Walks `e_m` back along the builder's polyline, dropping the points it passes: the curve
// across a junction then begins before the stop line.
void trim_back(PolylineBuilder& b, double e_m) {
  while (e_m > 1e-9 && b.points.size() >= 2) {
    Vec2& last = b.points.back();
    const Vec2 prev = b.points[b.points.size() - 2];
    const double seg = std::hypot(last.x - prev.x, last.y - prev.y);
    if (seg <= e_m + 1e-3) {
      b.points.pop_back();
      b.widths.pop_back();
      b.s_m -= seg;
      e_m -= seg;
      continue;
    }
    const double f = e_m / seg;
    last = {last.x + f * (prev.x - last.x), last.y + f * (prev.y - last.y)};
    b.s_m -= e_m;
    e_m = 0;
  }
}

// A junction turn widened to a circular arc: it begins `back_m` before the stop line (the
// lane end p0) and ends `ahead_m` after the next lane's start p3 (either may be negative:
// the arc then begins or ends inside the junction, joined to the lane end straight).
struct WideTurn {
  double radius_m = 0;  // 0: the turn is wide enough as it is, or cannot be widened
  double back_m = 0, ahead_m = 0;
};

// The junction turn from `p0` (heading h0) to `p3` (heading h1) widened to the widest arc up
// to kMinTurnRadiusM (widest_radius) within `room_back_m` / `room_ahead_m`; radius 0 when the
// turn is wide enough already or cannot be widened.
WideTurn widen_turn(Vec2 p0, double h0, Vec2 p3, double h1, double room_back_m,
                    double room_ahead_m) {
  WideTurn w;
  const TurnGeometry t = turn_geometry(p0, h0, p3, h1);
  if (!t.turn || t.natural_radius() >= kMinTurnRadiusM) return w;
  const double r = widest_radius(t, room_back_m, room_ahead_m);
  if (r <= t.natural_radius() * 1.02) return w;
  w.radius_m = r;
  w.back_m = r * t.tan_half - t.d0;
  w.ahead_m = r * t.tan_half - t.d1;
  return w;
}

// Adds the arc of radius r from `a` (heading h0) turning by `turn` [rad], in steps of about
// 1 m (its last point is where the next lane is joined).
void add_arc(PolylineBuilder& b, Vec2 a, double h0, double turn, double r, double width_m) {
  const double side = turn > 0 ? 1.0 : -1.0;
  const Vec2 centre = {a.x - side * r * std::sin(h0), a.y + side * r * std::cos(h0)};
  const int n = std::max(2, static_cast<int>(std::ceil(r * std::abs(turn) / 1.0)));
  for (int k = 1; k <= n; ++k) {
    const double h = h0 + turn * k / n;
    b.add({centre.x + side * r * std::sin(h), centre.y - side * r * std::cos(h)}, width_m);
  }
}

}  // namespace

RoutePath route_path_with_lanes(const RoadGraph& g, const std::vector<std::string>& route, int lane,
                                const LaneChangeOptions& options) {
  RoutePath out;
  out.legs = plan_lanes(g, route, lane);
  PolylineBuilder b;
  double s_free_m = 0;  // [m] the path before this arc length stays as it is (lane changes)
  for (std::size_t i = 0; i < out.legs.size(); ++i) {
    RouteLeg& leg = out.legs[i];
    const LaneGeometry& a = *leg.entry_lane;
    const LaneGeometry& z = *leg.exit_lane;
    ALVINN_CHECK(!a.shape.empty() && !z.shape.empty());
    const std::vector<Vec2> shape_a = rounded_shape(a.shape);
    const std::vector<Vec2> shape_z = &a == &z ? shape_a : rounded_shape(z.shape);
    const std::vector<double> arc_a = arc_lengths(shape_a), arc_z = arc_lengths(shape_z);
    const double la = arc_a.back(), lz = arc_z.back();
    // The lane change's window on the entry lane (when there is one).
    const int lanes_crossed = std::max(1, std::abs(z.index - a.index));
    double c1 = la - std::min(options.end_before_m, 0.3 * la);
    const double c0 = std::max(0.0, c1 - options.length_m * lanes_crossed);
    if (c1 - c0 < options.min_length_m) c1 = std::min(la, c0 + options.min_length_m);
    // Where the lane is joined: its start, or later when the junction turn before it ends
    // on it.
    double ahead_m = 0;
    if (i > 0) {
      const LaneGeometry& prev = *out.legs[i - 1].exit_lane;
      const Vec2 p0 = b.points.back(), p3 = shape_a.front();
      if (std::hypot(p3.x - p0.x, p3.y - p0.y) > kJoinGapM) {
        const double h0 = lane_heading(prev, true), h1 = lane_heading(a, false);
        const double width = std::min(prev.width_m, a.width_m);
        const double room_ahead = std::min(0.3 * la, &a == &z ? la : c0 - 1.0);
        const WideTurn wide = widen_turn(p0, h0, p3, h1, b.s_m - s_free_m - 1.0, room_ahead);
        if (wide.radius_m > 0) {
          // Begin on the lane before its end (or straight on into the junction), turn on the
          // arc, and join the next lane where the arc ends.
          if (wide.back_m > 0) {
            trim_back(b, wide.back_m);
          } else {
            b.add({p0.x - wide.back_m * std::cos(h0), p0.y - wide.back_m * std::sin(h0)}, width);
          }
          add_arc(b, b.points.back(), h0, wrap_angle(h1 - h0), wide.radius_m, width);
          ahead_m = std::max(0.0, wide.ahead_m);
        } else {
          add_crossing(b, p0, h0, p3, h1, width);
        }
      }
    }
    b.add(point_on(shape_a, arc_a, ahead_m), a.width_m);
    leg.s_begin_m = b.s_m - ahead_m;
    s_free_m = b.s_m;
    if (&a == &z) {
      for (std::size_t k = 0; k < shape_a.size(); ++k)
        if (arc_a[k] > ahead_m) b.add(shape_a[k], a.width_m);
    } else {
      // A lane change: on the entry lane, then a smooth blend (smoothstep of the lateral
      // shift) onto the exit lane, finished before the junction; lanes of one edge run side
      // by side, so points at the same fraction of their lengths face each other.
      const double fz = la > 0 ? lz / la : 1.0;
      for (std::size_t k = 0; k < shape_a.size() && arc_a[k] < c0; ++k)
        if (arc_a[k] > ahead_m) b.add(shape_a[k], a.width_m);
      const int steps = std::max(2, static_cast<int>(std::ceil((c1 - c0) / 1.0)));
      const double w = std::min(a.width_m, z.width_m);
      for (int k = 0; k <= steps; ++k) {
        const double u = c0 + (c1 - c0) * k / steps;
        const double t = static_cast<double>(k) / steps;
        const double blend = t * t * (3 - 2 * t);
        const Vec2 pa = point_on(shape_a, arc_a, u), pz = point_on(shape_z, arc_z, u * fz);
        b.add({pa.x + blend * (pz.x - pa.x), pa.y + blend * (pz.y - pa.y)}, w);
        if (k == 0) leg.change_begin_m = b.s_m;
      }
      leg.change_end_m = b.s_m;
      s_free_m = b.s_m;
      for (std::size_t k = 0; k < shape_z.size(); ++k)
        if (arc_z[k] > c1 * fz) b.add(shape_z[k], z.width_m);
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
