#pragma once
// Gap acceptance for the lane changes of the ego's path (MOBIL's safety criterion, Kesting,
// Treiber and Helbing 2007): a change may begin only while the target lane has room beside
// the ego, ahead and behind, and the vehicle that would follow the ego there would not have
// to brake harder than a safe limit (IDM). The path's lane changes are fixed; what the check
// changes is when the car reaches one: while the gap is unsafe it waits before the change
// (or before the junction just ahead of it), as a driver waits for a gap to reach a turn lane.

#include <limits>
#include <string>
#include <vector>

#include "drive/world/route_lanes.h"
#include "drive/world/route_planner.h"
#include "drive/world/world_types.h"

namespace alvinn::drive {

// How much room a lane change needs (defaults: MOBIL's b_safe, SUMO's default vehicle type
// for the follower's IDM).
struct LaneChangeGapParams {
  double min_gap_m = 2.0;            // [m] bumper to bumper, ahead and behind, at least
  double safe_decel_mps2 = 4.0;      // [m/s^2] the new follower must not need to brake harder
  double follower_accel_mps2 = 2.6;  // [m/s^2] IDM a of the follower
  double follower_decel_mps2 = 4.5;  // [m/s^2] IDM b of the follower
  double headway_s = 1.0;            // [s] IDM time headway of the follower and the ego
  double look_ahead_m = 80.0;        // [m] changes farther ahead of the front are not checked
};

// Where the ego must wait for a lane change, if anywhere.
struct LaneChangeGate {
  // [m] arc length on the path the front must not pass now: the start of the next lane
  // change, or the stop line of the junction just before it when the change begins right
  // behind that junction; +inf when the next change has room or none is near.
  double gate_s_m = std::numeric_limits<double>::infinity();
  std::string blocker_id;  // the vehicle in the target lane that leaves no room ("" = none)
};

// Checks the next lane change of `lanes` whose start the front (arc length `s_front_m`) has
// not passed. `s_centre_m` is the car's centre on the path, `speed_mps` its speed,
// `length_m` its length; `traffic` the other vehicles (centre poses). Vehicles count as in
// the target lane when their centre lies within the lane's half width of its centre line and
// they head its way. Cheap: nothing is done unless a change is within look_ahead_m.
// A change across two or more lanes needs room on each lane it crosses (`graph` has them;
// null: only the target lane is checked).
LaneChangeGate lane_change_gate(const RouteLanes& lanes, const RoadGraph* graph, double s_centre_m,
                                double s_front_m, double speed_mps, double length_m,
                                const std::vector<VehicleState>& traffic,
                                const LaneChangeGapParams& params = {});

}  // namespace alvinn::drive
