#include "render/tessellate.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/render/test_scenes.h"

namespace alvinn::render {
namespace {

double length(const std::vector<Point2>& l) {
  double s = 0;
  for (std::size_t i = 1; i < l.size(); ++i)
    s += std::hypot(l[i].x - l[i - 1].x, l[i].y - l[i - 1].y);
  return s;
}

TEST(Tessellate, StripCoversLengthTimesWidth) {
  std::vector<GroundVertex> tris;
  append_strip({{0, 0}, {10, 0}, {20, 0}}, 1.5, {1, 1, 1}, tris);
  ASSERT_EQ(tris.size(), 12u);
  double area = 0;
  for (std::size_t t = 0; t < tris.size(); t += 3) {
    const auto &a = tris[t], &b = tris[t + 1], &c = tris[t + 2];
    area += 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
  }
  EXPECT_NEAR(std::abs(area), 20 * 3.0, 1e-4);
}

TEST(Tessellate, DashedMarkingPaintsDashOverPeriod) {
  Marking m{{{0, 0}, {90, 0}}, MarkingKind::kDashed, 0.15, 3.0, 6.0};
  const auto pieces = marking_pieces(m, 0.0, 1);
  ASSERT_EQ(pieces.size(), 10u);
  for (const auto& p : pieces) EXPECT_NEAR(length(p), 3.0, 1e-9);
  EXPECT_NEAR(pieces[1].front().x, 9.0, 1e-9);
}

TEST(Tessellate, WearRemovesAboutThatFractionDeterministically) {
  Marking m{{{0, 0}, {1000, 0}}, MarkingKind::kSolid, 0.15};
  const auto worn = marking_pieces(m, 0.3, 42);
  double painted = 0;
  for (const auto& p : worn) painted += length(p);
  EXPECT_NEAR(painted / 1000.0, 0.7, 0.06);
  EXPECT_EQ(marking_pieces(m, 0.3, 42).size(), worn.size());
  EXPECT_NE(marking_pieces(m, 0.3, 43).size() + 1000 * marking_pieces(m, 0.3, 43)[0][0].x,
            worn.size() + 1000 * worn[0][0].x);
}

TEST(Tessellate, TilesPartitionEveryTriangle) {
  const Scene scene = testing::road_scene(+1);
  const GroundGeometry g = tessellate(scene, Appearance{}, 25.0);
  EXPECT_GT(g.tiles.size(), 4u);
  std::size_t road_vertices = 0;
  for (const auto& t : g.tiles) {
    road_vertices += t.layers[kRoadLayer].size();
    for (const auto& layer : t.layers) {
      for (const auto& v : layer) {
        EXPECT_GE(v.x, t.min.x);
        EXPECT_LE(v.x, t.max.x);
      }
    }
  }
  std::vector<GroundVertex> direct;
  for (const auto& r : scene.roads) append_strip(r.centre, 0.5 * r.width_m, {0, 0, 0}, direct);
  EXPECT_EQ(road_vertices, direct.size());
}

TEST(Tessellate, RoadIsDarkerThanGrassAndMarkingsBrighter) {
  const GroundGeometry g = tessellate(testing::road_scene(0), Appearance{});
  float road = -1, paint = -1;
  for (const auto& t : g.tiles) {
    if (!t.layers[kRoadLayer].empty()) road = t.layers[kRoadLayer][0].g;
    if (!t.layers[kMarkingLayer].empty()) paint = t.layers[kMarkingLayer][0].r;
  }
  EXPECT_LT(road, g.grass[1]);
  EXPECT_GT(paint, 0.6f);
}

}  // namespace
}  // namespace alvinn::render
