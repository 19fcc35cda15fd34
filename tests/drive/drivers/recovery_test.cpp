// Recovery views: the shifted and rotated poses and the expert's labels from them.
#include "drive/drivers/recovery.h"

#include <gtest/gtest.h>

#include <cmath>

namespace alvinn::drive {
namespace {

Path straight_east() { return Path({{0, 0}, {500, 0}}, {}); }

TEST(Recovery, ShiftMovesToTheCarsLeftAndRotates) {
  const EgoPose p{10, 5, M_PI / 2, 7};  // heading north: left is -x
  const EgoPose s = shifted_pose(p, 0.5, 0.1);
  EXPECT_NEAR(s.x, 9.5, 1e-12);
  EXPECT_NEAR(s.y, 5.0, 1e-12);
  EXPECT_NEAR(s.heading_rad, M_PI / 2 + 0.1, 1e-12);
  EXPECT_EQ(s.speed_mps, 7);
}

TEST(Recovery, ExpertSteersBackFromAShiftedPose) {
  const Path path = straight_east();
  const ExpertParams ep;
  const EgoPose centre{100, 0, 0, 10};
  EXPECT_NEAR(expert_curvature_from_pose(path, centre, ep), 0.0, 1e-12);
  // Left of the lane: steer right (negative); right of it: steer left.
  EXPECT_LT(expert_curvature_from_pose(path, shifted_pose(centre, 0.6, 0), ep), -1e-4);
  EXPECT_GT(expert_curvature_from_pose(path, shifted_pose(centre, -0.6, 0), ep), 1e-4);
  // Rotated to the left: steer right.
  EXPECT_LT(expert_curvature_from_pose(path, shifted_pose(centre, 0, 0.1), ep), -1e-4);
  // The hinted projection agrees with the full search.
  const PathProjection hint = path.project({100, 0});
  const EgoPose s = shifted_pose(centre, 0.6, -0.05);
  EXPECT_DOUBLE_EQ(expert_curvature_from_pose(path, s, ep, &hint),
                   expert_curvature_from_pose(path, s, ep));
}

}  // namespace
}  // namespace alvinn::drive
