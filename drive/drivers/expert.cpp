#include "drive/drivers/expert.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace alvinn::drive {

double lookahead_m(const ExpertParams& p, double v) {
  return std::clamp(p.lookahead_min_m + p.lookahead_gain_s * v, p.lookahead_min_m,
                    p.lookahead_max_m);
}

double adaptive_lookahead_m(const ExpertParams& p, double v, const CurvatureProfile& c,
                            double s) {
  const double ld = lookahead_m(p, v);
  // A look-ahead near the radius cuts the corner: the target swings onto the arc while the
  // car is still on the straight. Short of it, pure pursuit follows the arc itself.
  const double kappa = c.max_between(s, s + ld, 0.5);
  if (kappa <= 1e-6) return ld;
  return std::clamp(p.curve_radius_fraction / kappa, std::min(p.lookahead_floor_m, ld), ld);
}

double pure_pursuit_curvature(const EgoPose& ego, Vec2 target) {
  const double dx = target.x - ego.x, dy = target.y - ego.y;
  const double c = std::cos(ego.heading_rad), s = std::sin(ego.heading_rad);
  // Target in the car's frame: x forward, y to the left.
  const double lx = c * dx + s * dy;
  const double ly = -s * dx + c * dy;
  const double d2 = lx * lx + ly * ly;
  if (d2 < 1e-9) return 0;
  return 2.0 * ly / d2;
}

Action Expert::act(const Observation& /*obs*/, const PolicyContext& ctx) {
  ALVINN_CHECK(ctx.route && ctx.ego && ctx.on_route);
  const CurvatureProfile* curv = ctx.curvature;
  if (!curv) {
    if (own_for_ != ctx.route || own_length_m_ != ctx.route->length_m()) {
      own_ = CurvatureProfile(*ctx.route);
      own_for_ = ctx.route;
      own_length_m_ = ctx.route->length_m();
    }
    curv = &own_;
  }
  const double ld = adaptive_lookahead_m(params_, ctx.ego->speed_mps, *curv, ctx.on_route->s_m);
  const Vec2 target = ctx.route->point_at(ctx.on_route->s_m + ld);
  Action a;
  a.curvature_per_m = pure_pursuit_curvature(*ctx.ego, target);
  a.who = Driver::kExpert;
  return a;
}

}  // namespace alvinn::drive
