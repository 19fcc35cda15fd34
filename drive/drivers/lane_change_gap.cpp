#include "drive/drivers/lane_change_gap.h"

#include <algorithm>
#include <cmath>

namespace alvinn::drive {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kHeadingTolRad = 0.6;  // [rad] a vehicle heading this far off is not in lane
constexpr double kNearM = 100.0;        // [m] vehicles farther from the ego are not looked at

// Projection of `p` onto polyline `shape`: arc length [m], distance [m] and segment heading.
struct LaneSpot {
  double s_m = 0;
  double dist_m = kInf;
  double heading_rad = 0;
};
LaneSpot project_on(const std::vector<Vec2>& shape, Vec2 p) {
  LaneSpot best;
  double s0 = 0;
  for (std::size_t i = 0; i + 1 < shape.size(); ++i) {
    const Vec2 a = shape[i], b = shape[i + 1];
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double len = std::hypot(dx, dy);
    if (len < 1e-9) continue;
    // On the lane's extent only: its extension before the start is another lane's (the
    // one behind the junction), where cars wait beside the ego.
    const double t = ((p.x - a.x) * dx + (p.y - a.y) * dy) / (len * len);
    const double tc = std::clamp(t, 0.0, 1.0);
    const double ex = a.x + tc * dx - p.x, ey = a.y + tc * dy - p.y;
    const double d = std::hypot(ex, ey);
    if (d < best.dist_m) best = {s0 + tc * len, d, std::atan2(dy, dx)};
    s0 += len;
  }
  return best;
}

// [m/s^2] IDM's braking term for a vehicle at `v` following one at `v_lead` at `gap`.
double idm_brake(double v, double v_lead, double gap, double a, double b, double s0, double T) {
  const double s_star = s0 + std::max(0.0, v * T + v * (v - v_lead) / (2 * std::sqrt(a * b)));
  const double g = std::max(gap, 0.1);
  return a * (s_star / g) * (s_star / g);
}

// The vehicle of `traffic` on `lane` that leaves the ego, at arc length `ego_s` of that lane
// [m] and speed `v`, no room there ("" when there is room).
std::string blocker_on(const LaneGeometry& lane, double ego_s, double v, double length_m,
                       const std::vector<VehicleState>& traffic, const LaneChangeGapParams& p) {
  const double half_w = 0.5 * lane.width_m;
  double lead_gap = kInf, follow_gap = kInf, lead_v = 0, follow_v = 0;
  std::string lead_id, follow_id;
  for (const VehicleState& other : traffic) {
    const LaneSpot spot = project_on(lane.shape, {other.x, other.y});
    if (spot.dist_m > half_w) continue;
    if (std::abs(std::remainder(other.heading_rad - spot.heading_rad, 2 * M_PI)) > kHeadingTolRad)
      continue;
    const double ds = spot.s_m - ego_s;
    if (std::abs(ds) > kNearM) continue;
    const double gap = std::abs(ds) - 0.5 * (length_m + other.length_m);
    if (ds > 0 && gap < lead_gap) {
      lead_gap = gap;
      lead_v = other.speed_mps;
      lead_id = other.id;
    } else if (ds <= 0 && gap < follow_gap) {
      follow_gap = gap;
      follow_v = other.speed_mps;
      follow_id = other.id;
    }
  }
  const double a = p.follower_accel_mps2, b = p.follower_decel_mps2;
  // Behind: room, and the follower's braking for the ego (MOBIL's safety criterion).
  if (!follow_id.empty() &&
      (follow_gap < p.min_gap_m ||
       idm_brake(follow_v, v, follow_gap, a, b, p.min_gap_m, p.headway_s) > p.safe_decel_mps2)) {
    return follow_id;
  }
  // Ahead: room, and the ego's own braking behind the new leader.
  if (!lead_id.empty() &&
      (lead_gap < p.min_gap_m ||
       idm_brake(v, lead_v, lead_gap, a, b, p.min_gap_m, p.headway_s) > p.safe_decel_mps2)) {
    return lead_id;
  }
  return "";
}

}  // namespace

LaneChangeGate lane_change_gate(const RouteLanes& lanes, const RoadGraph* graph, double s_centre_m,
                                double s_front_m, double speed_mps, double length_m,
                                const std::vector<VehicleState>& traffic,
                                const LaneChangeGapParams& p) {
  LaneChangeGate out;
  const auto& spans = lanes.spans();
  // The first span that ends after the front: the change on it or a later one.
  auto it = std::lower_bound(spans.begin(), spans.end(), s_front_m,
                             [](const RouteEdgeSpan& e, double v) { return e.s_end_m < v; });
  const RouteEdgeSpan* span = nullptr;
  for (; it != spans.end(); ++it) {
    if (it->change_begin_m - s_front_m > p.look_ahead_m ||
        it->s_begin_m - s_front_m > p.look_ahead_m)
      return out;
    if (it->change_begin_m >= s_front_m && it->exit_lane && it->entry_lane &&
        it->exit_lane != it->entry_lane) {
      span = &*it;
      break;
    }
  }
  if (!span) return out;
  // The ego's place along the target lane: lanes of one edge run side by side, so the arc
  // length from the edge's start is the same on each (before the edge, negative).
  const double ego_s = s_centre_m - span->s_begin_m;
  const int from = span->entry_lane->index, to = span->exit_lane->index;
  const LaneGeometry* crossed[16] = {span->exit_lane};
  int n = 1;
  if (graph) {
    n = 0;
    for (const LaneGeometry* l : graph->lanes(span->edge_id)) {
      const bool between =
          from < to ? (l->index > from && l->index <= to) : (l->index < from && l->index >= to);
      if (between && n < 16) crossed[n++] = l;
    }
    if (n == 0) crossed[n++] = span->exit_lane;
  }
  for (int k = 0; k < n && out.blocker_id.empty(); ++k) {
    if (crossed[k]->shape.size() < 2) continue;
    out.blocker_id = blocker_on(*crossed[k], ego_s, speed_mps, length_m, traffic, p);
  }
  if (out.blocker_id.empty()) return out;
  out.gate_s_m = span->change_begin_m;
  // A change that begins right behind a junction: wait before the junction, not in it.
  const auto& crossings = lanes.crossings();
  const std::size_t c = lanes.next_crossing(s_front_m);
  if (c < crossings.size() && crossings[c].s_exit_m <= span->s_begin_m + 1e-6 &&
      span->change_begin_m - crossings[c].s_exit_m < length_m + p.min_gap_m &&
      crossings[c].s_stop_m < span->change_begin_m) {
    out.gate_s_m = crossings[c].s_stop_m;
  }
  return out;
}

}  // namespace alvinn::drive
