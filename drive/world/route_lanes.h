#pragma once
// Which SUMO lanes the ego's centre-line Path runs on: for each route edge the lane where the
// path enters it and the lane it leaves it by, with their arc lengths on the path; the
// junction crossings between edges (stop line, the link from lane to lane) and the lane speed
// limits along the path. Pure geometry on the network read back from SUMO, taken from the
// lanes the route planner chose for the path.

#include <cstddef>
#include <string>
#include <vector>

#include "drive/world/path.h"
#include "drive/world/route_planner.h"
#include "drive/world/world_types.h"

namespace alvinn::drive {

class RoadGraph;

// One route edge as the path drives it.
struct RouteEdgeSpan {
  std::string edge_id;
  const LaneGeometry* entry_lane = nullptr;  // the lane the path is on at the edge's start
  const LaneGeometry* exit_lane = nullptr;   // ... and at its end (its link leads on)
  double s_begin_m = 0;                      // [m] arc length of the edge's start on the path
  double s_end_m = 0;                        // [m] of its end (the stop line before a junction)
  double change_begin_m = -1;  // [m] lane change from entry to exit lane between these two
  double change_end_m = -1;    //     (both -1 when the edge is driven on one lane)
};

// Leaving `from_lane` at its end (arc length s_stop_m, SUMO's stop line) for `to_lane`,
// which begins at s_exit_m: one link of a junction, signalled or not.
struct RouteCrossing {
  std::string from_lane;
  std::string to_lane;
  double s_stop_m = 0;  // [m]
  double s_exit_m = 0;  // [m]
  double turn_rad = 0;  // [rad] heading change across the junction, positive = left
};

// The lanes of one route along its path. Copies are independent; nothing allocates after
// construction. Points into the RoadGraph's network, which must outlive it.
class RouteLanes {
 public:
  RouteLanes() = default;
  // The lanes route_path_with_lanes() planned (drive/world/route_planner.h): each leg an
  // edge span, each pair of consecutive legs a crossing (from the first's exit lane to the
  // second's entry lane, with the first's turn).
  explicit RouteLanes(const RoutePath& route);

  const std::vector<RouteEdgeSpan>& spans() const { return spans_; }
  const std::vector<RouteCrossing>& crossings() const { return crossings_; }
  // Index of the first crossing whose stop line is at or after arc length s [m]
  // (crossings().size() when none).
  std::size_t next_crossing(double s_m) const;
  // [m/s] SUMO's speed limit at arc length s: the lane's, or inside a junction the lower of
  // the lanes before and after it; +inf when the path has no matched lanes there.
  double speed_limit_at(double s_m) const;
  // Arc lengths [m] where the speed limit changes after s_m, with the new limit [m/s].
  struct LimitChange {
    double s_m;
    double speed_mps;
  };
  // Appends the limit changes in (s0, s1] to `out` (cleared first).
  void limit_changes(double s0_m, double s1_m, std::vector<LimitChange>& out) const;

 private:
  std::vector<RouteEdgeSpan> spans_;  // edges with lanes, in path order
  std::vector<RouteCrossing> crossings_;
};

}  // namespace alvinn::drive
