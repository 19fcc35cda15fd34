#pragma once
// The scripted expert: pure pursuit on the route's lane centre line with a speed-dependent
// look-ahead. Deterministic; it reads the true pose and route from the PolicyContext.

#include "drive/drivers/policy.h"

namespace alvinn::drive {

struct ExpertParams {
  double lookahead_min_m = 5.0;   // [m] look-ahead at standstill
  double lookahead_gain_s = 0.6;  // [s] look-ahead grows by this times the speed
  double lookahead_max_m = 25.0;  // [m]
};

// Look-ahead distance [m] at speed v [m/s].
double lookahead_m(const ExpertParams& p, double speed_mps);

// Pure-pursuit curvature [1/m] that steers the rear axle at `ego` onto `target` (positive =
// target to the left). Zero when the target is at the car.
double pure_pursuit_curvature(const EgoPose& ego, Vec2 target);

// The expert Policy. Needs ctx.route, ctx.ego and ctx.on_route (ALVINN_CHECK otherwise).
class Expert : public Policy {
 public:
  explicit Expert(ExpertParams params = {}) : params_(params) {}
  Action act(const Observation& obs, const PolicyContext& ctx) override;
  std::string name() const override { return "expert"; }

 private:
  ExpertParams params_;
};

}  // namespace alvinn::drive
