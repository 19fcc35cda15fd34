#include "drive/episodes/monitor.h"

#include <algorithm>
#include <cmath>

namespace alvinn::drive {
namespace {

// Half-extent of box `b` projected on axis (ax, ay).
double half_extent(const Box& b, double ax, double ay) {
  const double c = std::cos(b.heading_rad), s = std::sin(b.heading_rad);
  return 0.5 * b.length_m * std::abs(c * ax + s * ay) +
         0.5 * b.width_m * std::abs(-s * ax + c * ay);
}

}  // namespace

bool boxes_overlap(const Box& a, const Box& b) {
  const double dx = b.centre.x - a.centre.x, dy = b.centre.y - a.centre.y;
  const double ra = 0.5 * std::hypot(a.length_m, a.width_m),
               rb = 0.5 * std::hypot(b.length_m, b.width_m);
  if (dx * dx + dy * dy > (ra + rb) * (ra + rb)) return false;
  for (const Box* box : {&a, &b}) {
    const double c = std::cos(box->heading_rad), s = std::sin(box->heading_rad);
    for (const auto& [ax, ay] : {std::pair{c, s}, std::pair{-s, c}}) {
      const double dist = std::abs(dx * ax + dy * ay);
      if (dist > half_extent(a, ax, ay) + half_extent(b, ax, ay)) return false;
    }
  }
  return true;
}

double EpisodeMetrics::interventions_per_km() const {
  return distance_m > 0 ? interventions / km() : 0.0;
}

double EpisodeMetrics::autonomy_pct() const {
  if (elapsed_s <= 0) return 0.0;
  return (1.0 - (interventions * 6.0 + unfinished_charged_s) / elapsed_s) * 100.0;
}

double EpisodeMetrics::pilotnet_autonomy_pct() const {
  if (elapsed_s <= 0) return 0.0;
  return (1.0 - interventions * 6.0 / elapsed_s) * 100.0;
}

Assessment Monitor::assess(const Box& ego, const PathProjection& proj, double half_lane_m,
                           const std::vector<VehicleState>& traffic, EpisodeMetrics& m) {
  Assessment a;
  a.lateral_offset_m = proj.lateral_m;
  a.heading_error_rad = wrap_angle(ego.heading_rad - proj.heading_rad);
  const double abs_off = std::abs(a.lateral_offset_m);
  m.sum_abs_offset_m += abs_off;
  m.max_abs_offset_m = std::max(m.max_abs_offset_m, abs_off);

  // The body's outermost point to the side, with the heading error taken into account.
  const double reach = abs_off + 0.5 * ego.width_m * std::cos(a.heading_error_rad) +
                       0.5 * ego.length_m * std::abs(std::sin(a.heading_error_rad));
  a.body_reach_m = reach;
  const bool departed = reach > half_lane_m;
  a.lane_departure = departed && !was_departed_;
  was_departed_ = departed;
  if (a.lane_departure) ++m.lane_departures;

  now_.clear();
  for (const VehicleState& v : traffic) {
    const Box b{{v.x, v.y}, v.heading_rad, v.length_m, v.width_m};
    if (!boxes_overlap(ego, b)) continue;
    now_.push_back(v.id);
    if (std::find(contacts_.begin(), contacts_.end(), v.id) == contacts_.end()) a.collision = true;
  }
  std::swap(contacts_, now_);
  if (a.collision) ++m.collisions;

  a.intervention = abs_off > rule_.max_offset_m || (rule_.on_collision && a.collision);
  if (a.intervention) {
    if (m.interventions == 0) m.first_intervention_m = m.distance_m;
    ++m.interventions;
    was_departed_ = false;
  }
  return a;
}

}  // namespace alvinn::drive
