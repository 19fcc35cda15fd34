// Recovery views' geometry and labels, the episode seeds, and the dataset-to-trainer adapter.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "drive/drivers/recovery.h"
#include "drive/episodes/rollout.h"
#include "drive/dagger/training_input.h"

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

TEST(Rollout, EpisodeSeedsAreDistinctRepeatableAndInSumoRange) {
  std::set<std::uint64_t> seen;
  for (int it = 0; it < 5; ++it) {
    for (int s = 0; s < 3; ++s) {
      for (int e = 0; e < 10; ++e) {
        const std::uint64_t v = episode_seed(1, "collect", it, s, e);
        EXPECT_EQ(v, episode_seed(1, "collect", it, s, e));
        EXPECT_GE(v, 1u);
        EXPECT_LT(v, 2147483647u);
        seen.insert(v);
      }
    }
  }
  EXPECT_EQ(seen.size(), 150u);
  EXPECT_NE(episode_seed(1, "collect", 0, 0, 0), episode_seed(1, "validation", 0, 0, 0));
  EXPECT_NE(episode_seed(1, "collect", 0, 0, 0), episode_seed(2, "collect", 0, 0, 0));
}

TEST(SampleSetAdapter, FillReordersChannelsAndCopiesLabels) {
  datasets::SampleSet s;
  s.rows = 2;
  s.cols = 3;
  s.channels = 2;
  for (int i = 0; i < 2; ++i) {
    for (int p = 0; p < 6; ++p) {
      s.frames.push_back(static_cast<std::uint8_t>(100 * i + p));       // channel 0
      s.frames.push_back(static_cast<std::uint8_t>(100 * i + 50 + p));  // channel 1
    }
    s.curvature_per_m.push_back(0.01 * (i + 1));
    s.bin.push_back(i);
    s.weight.push_back(0.5f + i);
    s.episode.push_back(0);
  }
  const SampleSetTrainingSet t(std::move(s));
  EXPECT_EQ(t.size(), 2u);
  EXPECT_EQ(t.frame_shape(), (nets::SampleShape{2, 2, 3}));
  const std::size_t idx[] = {1, 0};
  std::uint8_t frames[24];
  float k[2], w[2];
  t.fill(idx, frames, k, w);
  EXPECT_EQ(frames[0], 100);  // sample 1, channel 0, pixel 0
  EXPECT_EQ(frames[5], 105);  // channel 0, pixel 5
  EXPECT_EQ(frames[6], 150);  // channel 1 plane starts after 6 pixels
  EXPECT_EQ(frames[12], 0);   // sample 0
  EXPECT_EQ(frames[18], 50);
  EXPECT_FLOAT_EQ(k[0], 0.02f);
  EXPECT_FLOAT_EQ(w[1], 0.5f);
}

}  // namespace
}  // namespace alvinn::drive
