#pragma once
// The scripted expert: pure pursuit on the route's lane centre line. The look-ahead grows
// with speed and shrinks ahead of tight curves (to a fraction of their radius), so that
// junction turns down to ~8 m radius are tracked within ~0.5 m. Deterministic; it reads the
// true pose and route from the PolicyContext. Its speed is not its own: the scripted
// longitudinal controller (speed_planner.h) sets it for expert and learner alike.

#include <string>
#include <vector>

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
  // After a missed turn: when the car is farther than replan_offset_m [m] from the route and
  // on a lane of an edge the route does not take (inside a junction: the lane it is crossing
  // to), the label follows a route re-planned from there to the destination
  // (route_planner.h: replan_route), as a teacher in the passenger seat would steer. Needs
  // the context's world and route_edges; without them the route alone is followed.
  bool replan_off_route = true;
  double replan_offset_m = 0.5;  // [m]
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
  void reset(std::uint64_t seed) override;
  std::string name() const override { return "expert"; }
  // The edges of the route the last act() steered along when it had re-planned (empty when
  // it followed the context's route).
  const std::vector<std::string>& replanned_route() const { return replanned_; }

 private:
  // The re-planned route's path when the car has left the route (see ExpertParams), else
  // nullptr; builds it once per edge the car leaves to.
  const Path* replanned_path(const PolicyContext& ctx);

  ExpertParams params_;
  CurvatureProfile own_;              // when the context has none
  const Path* own_for_ = nullptr;     // the route own_ was built for
  double own_length_m_ = -1;          // [m] and its length (a new route at the same address)
  // Re-planning after a missed turn.
  std::string replanned_from_;        // the edge the re-plan starts on ("" = none)
  std::vector<std::string> replanned_, replan_edges_;  // its route (replan_edges_ kept)
  Path replan_path_;
  CurvatureProfile replan_curvature_;
  PathProjection replan_proj_;
};

}  // namespace alvinn::drive
