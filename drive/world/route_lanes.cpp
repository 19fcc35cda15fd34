#include "drive/world/route_lanes.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace alvinn::drive {

RouteLanes::RouteLanes(const RoutePath& route) {
  const RouteLeg* prev = nullptr;  // the leg before, when it had lanes
  for (const RouteLeg& leg : route.legs) {
    if (!leg.entry_lane || !leg.exit_lane || leg.s_end_m < leg.s_begin_m) {
      prev = nullptr;
      continue;
    }
    if (prev) {
      crossings_.push_back({prev->exit_lane->id, leg.entry_lane->id, prev->s_end_m,
                            std::max(leg.s_begin_m, prev->s_end_m), prev->turn_rad});
    }
    spans_.push_back({leg.edge, leg.entry_lane, leg.exit_lane, leg.s_begin_m, leg.s_end_m,
                      leg.change_begin_m, leg.change_end_m});
    prev = &leg;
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
