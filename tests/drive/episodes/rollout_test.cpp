// The seeds of rollout episodes.
#include "drive/episodes/rollout.h"

#include <gtest/gtest.h>

#include <set>

namespace alvinn::drive {
namespace {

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

}  // namespace
}  // namespace alvinn::drive
