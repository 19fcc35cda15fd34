#pragma once
// Where the ego's route meets junctions, in the arc length of the path it follows: for
// each edge the lane the path keeps to (its index and the number of lanes beside it), and
// for each junction the stop line (the end of the incoming lane), the start of the outgoing
// lane and the connection between them. The episode's infraction checks (red lights,
// right of way, missed turns, off-road) use it. Pure geometry over the RoadGraph, no SUMO.

#include <string>
#include <vector>

#include "drive/world/path.h"
#include "drive/world/route_planner.h"

namespace alvinn::drive {

// One edge of the route as the path drives it.
struct RouteLeg {
  std::string edge;
  std::string lane;      // the lane the path follows
  int lane_index = 0;    // 0 = rightmost
  int lane_count = 1;    // lanes of the edge
  double s_begin_m = 0;  // [m] path arc length where the lane starts
  double s_end_m = 0;    // [m] and ends (the stop line when a junction follows)
};

// One junction the route passes through.
struct JunctionCrossing {
  std::string from_lane;  // the incoming lane (route leg i)
  std::string to_lane;    // the connection's lane on the next edge (a lane from_lane links to)
  double s_stop_m = 0;    // [m] the stop line: where from_lane ends
  double s_exit_m = 0;    // [m] where the next leg's lane starts
  double turn_rad = 0;    // [rad] heading change across the junction, positive = left
};

struct RouteLayout {
  std::vector<RouteLeg> legs;                 // one per route edge, in order
  std::vector<JunctionCrossing> crossings;    // one per pair of consecutive edges, in order
};

// The layout of `route` (edges, as given to route_path) along `path` (route_path's result).
RouteLayout route_layout(const RoadGraph& g, const std::vector<std::string>& route,
                         const Path& path);

}  // namespace alvinn::drive
