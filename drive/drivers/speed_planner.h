#pragma once
// The scripted longitudinal controller's planning half, shared by expert and learner (the
// learner only steers; as in ALVINN and PilotNet the speed is scripted): from the route
// ahead it plans the fastest speed that respects the lane speed limits, a lateral
// acceleration limit in curves and junction turns, red and amber lights and the right of
// way at unsignalled junctions, braking ahead of time at a comfortable rate. Car following
// (IDM) is the other half (episodes/vehicle.h); the runner takes the lower acceleration.

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "drive/drivers/curvature_profile.h"
#include "drive/world/planner_params.h"
#include "drive/world/route_lanes.h"
#include "drive/world/signals.h"

namespace alvinn::drive {

// [m/s] the speed at which a curve of curvature |kappa| [1/m] gives lateral acceleration
// a_lat [m/s^2] (+inf on a straight).
double curve_speed_mps(double kappa_per_m, double a_lat_mps2);

// [m/s] the highest speed now from which braking at `decel` [m/s^2] reaches `limit_mps`
// within `distance_m` (the limit itself when the distance is <= 0).
double braking_envelope_mps(double limit_mps, double distance_m, double decel_mps2);

// [m/s^2] the acceleration over the next `dt_s` that keeps speed `v` under a limit
// `limit_mps` that starts `distance_m` ahead, braking no harder than `decel` unless it must
// (then exactly as hard as needed); positive when the car is below the braking curve; +inf
// for an infinite limit.
double accel_for_limit(double v_mps, double limit_mps, double distance_m, double decel_mps2,
                       double dt_s);

// Where the next junction link's state comes from: SUMO through World (SumoJunctions) or a
// script in tests.
class JunctionOracle {
 public:
  virtual ~JunctionOracle() = default;
  // The link of `crossing` now; with `with_foes` also the vehicles with priority over it.
  virtual LinkStatus status(const RouteCrossing& crossing, bool with_foes) = 0;
};

// What the planner sees at one control step.
struct PlanInput {
  const CurvatureProfile* curvature = nullptr;  // of the route's centre line (may be null)
  const RouteLanes* lanes = nullptr;        // its lanes (may be null: no limits, no junctions)
  JunctionOracle* junctions = nullptr;      // may be null: junctions are ignored
  double s_centre_m = 0;                    // [m] the car's centre on the path
  double front_ahead_m = 2.25;              // [m] front bumper ahead of the centre
  double speed_mps = 0;                     // [m/s]
  double target_speed_mps = 13;             // [m/s] the scenario's cruising speed
  double max_decel_mps2 = 8;                // [m/s^2] the car's hardest braking
  double max_accel_mps2 = 2;                // [m/s^2] its acceleration (to time a crossing)
  double length_m = 4.5;                    // [m] the car's length (to clear a junction)
  double dt_s = 0.1;                        // [s] control period
  // The vehicle ahead on the path: where its rear is [m of arc length] (+inf when none) and
  // its speed [m/s]. A slow one just past a junction leaves the ego no room there: the ego
  // then waits at the stop line instead of stopping across the junction.
  double leader_rear_s_m = std::numeric_limits<double>::infinity();
  double leader_speed_mps = 0;
  // [m] arc length the front must not pass for now: a lane change of the path whose target
  // lane has no safe gap (lane_change_gate(), drivers/lane_change_gap.h); +inf when none.
  // The car stops before it when it can, and otherwise goes on.
  double lane_change_gate_s_m = std::numeric_limits<double>::infinity();
};

// Why the plan is what it is (for tests and diagnostics).
enum class PlanReason {
  kCruise,
  kSpeedLimit,
  kCurve,
  kRedLight,
  kYield,
  kKeepClear,
  kLaneChange,
  kStopSign
};
const char* plan_reason_name(PlanReason r);

// One step's plan: cruise at `cruise_mps` (IDM's desired speed) but accelerate no more than
// `accel_limit_mps2` (+inf when nothing ahead binds).
struct SpeedPlan {
  double cruise_mps = 0;  // [m/s] the target speed capped by the lane's limit here
  double accel_limit_mps2 = std::numeric_limits<double>::infinity();  // [m/s^2]
  PlanReason reason = PlanReason::kCruise;  // the binding constraint
  bool stopping = false;                    // the plan stops at the next stop line
};

// Plans each step; keeps one decision across steps: a light that turned amber too close to
// stop comfortably is driven through (not braked for later). It also keeps the junction
// clear: while a slow vehicle just beyond the junction (PlanInput::leader_*) leaves the ego
// no room there, it waits at the stop line. At a stop sign (SUMO's link states 's' of a
// priority_stop junction and 'w' of an allway_stop one) it first comes to a full stop at the
// line and remembers that it did; then it gives way as at any minor road. reset() at each
// episode start.
class SpeedPlanner {
 public:
  explicit SpeedPlanner(PlannerParams params = {}) : params_(params) {}
  void reset() {
    committed_ = kNone;
    stopped_at_ = kNone;
  }
  SpeedPlan plan(const PlanInput& in);
  const PlannerParams& params() const { return params_; }

 private:
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  PlannerParams params_;
  std::size_t committed_ = kNone;   // crossing index driven through on amber
  std::size_t stopped_at_ = kNone;  // crossing index of a stop sign the car has stood at
  std::vector<RouteLanes::LimitChange> changes_;
};

}  // namespace alvinn::drive
