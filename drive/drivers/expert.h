#pragma once
// The scripted expert: pure pursuit on the route's lane centre line. The look-ahead grows
// with speed and shrinks ahead of tight curves (to a fraction of their radius), so that
// junction turns down to ~8 m radius are tracked within ~0.5 m. Deterministic; it reads the
// true pose and route from the PolicyContext. Its speed is not its own: the scripted
// longitudinal controller (speed_planner.h) sets it for expert and learner alike.

#include "drive/drivers/curvature_profile.h"
#include "drive/drivers/policy.h"

namespace alvinn::drive {

struct ExpertParams {
  double lookahead_min_m = 5.0;   // [m] look-ahead at standstill
  double lookahead_gain_s = 0.6;  // [s] look-ahead grows by this times the speed
  double lookahead_max_m = 25.0;  // [m]
  // In a curve ahead the look-ahead is at most this fraction of the curve's radius [-]...
  double curve_radius_fraction = 0.5;
  double lookahead_floor_m = 3.0;  // [m] ... but never shorter than this
};

// Look-ahead distance [m] at speed v [m/s] on a straight road.
double lookahead_m(const ExpertParams& p, double speed_mps);

// Look-ahead distance [m] at speed v with the rear axle at arc length s [m] of a path whose
// curvature is `curvature`: lookahead_m(), shortened before and in tight curves.
double adaptive_lookahead_m(const ExpertParams& p, double speed_mps,
                            const CurvatureProfile& curvature, double s_m);

// Pure-pursuit curvature [1/m] that steers the rear axle at `ego` onto `target` (positive =
// target to the left). Zero when the target is at the car.
double pure_pursuit_curvature(const EgoPose& ego, Vec2 target);

// The expert Policy. Needs ctx.route, ctx.ego and ctx.on_route (ALVINN_CHECK otherwise);
// uses ctx.curvature when given, else builds the route's profile itself (once per route).
class Expert : public Policy {
 public:
  explicit Expert(ExpertParams params = {}) : params_(params) {}
  Action act(const Observation& obs, const PolicyContext& ctx) override;
  std::string name() const override { return "expert"; }

 private:
  ExpertParams params_;
  CurvatureProfile own_;              // when the context has none
  const Path* own_for_ = nullptr;     // the route own_ was built for
  double own_length_m_ = -1;          // [m] and its length (a new route at the same address)
};

}  // namespace alvinn::drive
