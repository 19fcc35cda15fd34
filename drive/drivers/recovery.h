#pragma once
// Recovery views (ALVINN's shifted images, PilotNet's side cameras, rendered exactly here):
// the camera moved sideways and rotated away from the pose the car really had, each view
// labelled with the curvature the expert would steer from THAT pose.

#include <vector>

#include "drive/drivers/expert.h"
#include "drive/world/path.h"
#include "drive/world/world_types.h"

namespace alvinn::drive {

// Sideways shifts and rotations of the recovery views (ALVINN's shifted images).
struct RecoveryConfig {
  std::vector<double> shift_m = {-0.6, 0.6};  // [m] positive = left
  std::vector<double> yaw_deg = {-6.0, 6.0};  // [deg] positive = counter-clockwise
  int every_steps = 4;                        // render views at every n-th recorded step
};

// The expert's pure-pursuit curvature [1/m] from an arbitrary rear-axle pose on `route`
// (the same rule as Expert::act, which needs an episode context). `hint` speeds up the
// projection when the pose is near it (pass nullptr to search the whole route).
double expert_curvature_from_pose(const Path& route, const EgoPose& pose, const ExpertParams& p,
                                  const PathProjection* hint = nullptr);

// `pose` moved `shift_m` to its left (negative = right) and rotated by `yaw_rad`
// counter-clockwise; speed unchanged.
EgoPose shifted_pose(const EgoPose& pose, double shift_m, double yaw_rad);

}  // namespace alvinn::drive
