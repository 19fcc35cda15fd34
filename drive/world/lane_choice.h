#pragma once
// Lane choice shared by the route planner (route_planner.cpp) and the path builder
// (route_path.cpp): which lane the ego leaves an edge by and enters the next one on. Inside
// drive/world only.

#include <string>
#include <vector>

#include "drive/world/route_planner.h"

namespace alvinn::drive::route_detail {

// Direction [rad] of a lane's shape at its start or end (0 for a shape of one point).
double lane_heading(const LaneGeometry& l, bool at_end);
// Heading change [rad] from the end of `from`'s lane to the start of `to`'s, + = left.
double turn_between(const LaneGeometry& from, const LaneGeometry& to);
// Of `lanes`, the one whose SUMO index is nearest `want`, ties broken towards `tie`.
const LaneGeometry* nearest_lane(const std::vector<const LaneGeometry*>& lanes, int want, int tie);
// The lane of `next` that `exit` leads to, nearest lane index `want`; nullptr if none.
const LaneGeometry* entry_lane_from(const RoadGraph& g, const LaneGeometry& exit,
                                    const std::string& next, int want);
// The lane to leave `edge` by towards `next`: one that leads there, nearest the driver's
// lane `want`, ties towards the lane it entered on. `entry` itself when none leads there.
const LaneGeometry* exit_lane_to(const RoadGraph& g, const std::string& edge,
                                 const std::string& next, const LaneGeometry* entry, int want);
// The lane of `edge` nearest index `want` (the one the ego starts on).
const LaneGeometry* first_lane(const RoadGraph& g, const std::string& edge, int want);

}  // namespace alvinn::drive::route_detail
