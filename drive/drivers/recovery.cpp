#include "drive/drivers/recovery.h"

#include <cmath>

namespace alvinn::drive {

double expert_curvature_from_pose(const Path& route, const EgoPose& pose, const ExpertParams& p,
                                  const PathProjection* hint) {
  // A window wide enough for any shift we render, small enough to stay on this part of a loop.
  constexpr double kWindowM = 30.0;
  const Vec2 at{pose.x, pose.y};
  const PathProjection proj = hint ? route.project_near(at, *hint, kWindowM) : route.project(at);
  const Vec2 target = route.point_at(proj.s_m + lookahead_m(p, pose.speed_mps));
  return pure_pursuit_curvature(pose, target);
}

EgoPose shifted_pose(const EgoPose& pose, double shift_m, double yaw_rad) {
  EgoPose out = pose;
  out.x -= std::sin(pose.heading_rad) * shift_m;
  out.y += std::cos(pose.heading_rad) * shift_m;
  out.heading_rad = wrap_angle(pose.heading_rad + yaw_rad);
  return out;
}

}  // namespace alvinn::drive
