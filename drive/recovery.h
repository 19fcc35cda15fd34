#pragma once
// Recovery views (ALVINN's shifted images, PilotNet's side cameras, rendered exactly here):
// the camera moved sideways and rotated away from the pose the car really had, each view
// labelled with the curvature the expert would steer from THAT pose.

#include "drive/expert.h"
#include "drive/path.h"
#include "drive/world_types.h"

namespace alvinn::drive {

// The expert's pure-pursuit curvature [1/m] from an arbitrary rear-axle pose on `route`
// (the same rule as Expert::act, which needs an episode context). `hint` speeds up the
// projection when the pose is near it (pass nullptr to search the whole route).
double expert_curvature_from_pose(const Path& route, const EgoPose& pose, const ExpertParams& p,
                                  const PathProjection* hint = nullptr);

// `pose` moved `shift_m` to its left (negative = right) and rotated by `yaw_rad`
// counter-clockwise; speed unchanged.
EgoPose shifted_pose(const EgoPose& pose, double shift_m, double yaw_rad);

}  // namespace alvinn::drive
