// The expert after a missed turn, on real SUMO (the built-in town through libsumo): a car that
// left its route at a junction is labelled along a route re-planned from where it is, not
// back across the junction towards the route it left.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "drive/drivers/curvature_profile.h"
#include "drive/drivers/expert.h"
#include "drive/world/network_build.h"
#include "drive/world/route_planner.h"
#include "drive/world/scenario.h"
#include "drive/world/world.h"
#include "tests/drive/test_util.h"

namespace alvinn::drive {
namespace {

using testing::ScratchDir;

// The labels of an expert that re-plans and of one that does not, for a car at `pose`.
struct Labels {
  double replanning = 0, route_only = 0;
  std::vector<std::string> replanned;
};

class ExpertReplan : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("expert-replan");
    scenario_ = new Scenario(
        convert_network(materialize_builtin("town", dir_->file("b")), dir_->file("net")));
    world_ = new World(*scenario_, {});
  }
  static void TearDownTestSuite() {
    delete world_;
    delete scenario_;
    delete dir_;
  }

  // Straight east through j10 and j20: the route a learner leaves by turning left at j10.
  const std::vector<std::string> route_ = {"j00_j10", "j10_j20", "j20_j30"};

  Labels labels(const EgoPose& pose, std::size_t leg) const {
    const RoadGraph& g = world_->graph();
    const Path path = route_path(g, route_, 0);
    const CurvatureProfile curvature(path);
    const PathProjection proj = path.project({pose.x, pose.y});
    PolicyContext ctx{world_, &pose, &path, &proj, 0.1, 0, &curvature, &route_, leg};
    Expert replanning;
    ExpertParams off;
    off.replan_off_route = false;
    Expert route_only(off);
    Labels l;
    l.replanning = replanning.act({}, ctx).curvature_per_m;
    l.replanned = replanning.replanned_route();
    l.route_only = route_only.act({}, ctx).curvature_per_m;
    std::printf(
        "label [1/m]: re-planned %+.4f, route only %+.4f; re-planned route %s .. %s "
        "(%zu edges)\n",
        l.replanning, l.route_only, l.replanned.empty() ? "-" : l.replanned.front().c_str(),
        l.replanned.empty() ? "-" : l.replanned.back().c_str(), l.replanned.size());
    return l;
  }

  // The pose `s_m` along the centre line of the lane of `edge` with index `lane`, heading
  // along it, at `speed_mps`.
  static EgoPose on_lane(const std::string& edge, int lane, double s_m, double speed_mps) {
    const auto& lanes = world_->graph().lanes(edge);
    EXPECT_FALSE(lanes.empty()) << edge;
    const LaneGeometry& l = *lanes[std::min<std::size_t>(lane, lanes.size() - 1)];
    const Path p(l.shape, {});
    const Vec2 at = p.point_at(s_m);
    return EgoPose{at.x, at.y, p.heading_at(s_m), speed_mps};
  }

  static ScratchDir* dir_;
  static Scenario* scenario_;
  static World* world_;
};

ScratchDir* ExpertReplan::dir_ = nullptr;
Scenario* ExpertReplan::scenario_ = nullptr;
World* ExpertReplan::world_ = nullptr;

TEST_F(ExpertReplan, OnTheWrongRoadTheLabelFollowsTheNewRoute) {
  // 15 m up the road north of j10: the learner turned left where the route goes straight.
  const EgoPose pose = on_lane("j10_j11", 0, 15.0, 8.0);
  const Labels l = labels(pose, 0);
  ASSERT_FALSE(l.replanned.empty());
  EXPECT_EQ(l.replanned.front(), "j10_j11");
  EXPECT_EQ(l.replanned.back(), route_.back());  // on to the destination
  // Along the straight road it is on, while the old route's label turns hard right, back
  // across the junction.
  EXPECT_LT(std::abs(l.replanning), 0.002) << l.replanning;
  EXPECT_LT(l.route_only, -0.005) << l.route_only;
}

TEST_F(ExpertReplan, JustPastTheJunctionTheLabelDoesNotTurnBack) {
  // 4 m into the wrong exit, still slightly turned from the left turn (15° short of the road's
  // heading, i.e. pointing a little east of north).
  EgoPose pose = on_lane("j10_j11", 0, 4.0, 6.0);
  pose.heading_rad -= 15.0 * M_PI / 180.0;
  const Labels l = labels(pose, 0);
  ASSERT_FALSE(l.replanned.empty());
  EXPECT_EQ(l.replanned.front(), "j10_j11");
  EXPECT_GT(l.replanning, 0.0) << "turns on into the new road (left), got " << l.replanning;
  EXPECT_LT(l.route_only, 0.0) << "the old route is to the right, got " << l.route_only;
}

TEST_F(ExpertReplan, OnTheRouteNothingChanges) {
  // On the route's own lanes (a little off centre) the two experts agree to the bit.
  EgoPose pose = on_lane("j10_j20", 0, 40.0, 10.0);
  pose.y += 0.8;
  const Labels l = labels(pose, 1);
  EXPECT_TRUE(l.replanned.empty());
  EXPECT_EQ(l.replanning, l.route_only);
  // Without the route's edges in the context the expert follows the path alone.
  const RoadGraph& g = world_->graph();
  const Path path = route_path(g, route_, 0);
  const EgoPose wrong = on_lane("j10_j11", 0, 30.0, 8.0);
  const PathProjection proj = path.project({wrong.x, wrong.y});
  PolicyContext ctx{world_, &wrong, &path, &proj, 0.1, 0, nullptr};
  Expert e;
  e.act({}, ctx);
  EXPECT_TRUE(e.replanned_route().empty());
}

}  // namespace
}  // namespace alvinn::drive
