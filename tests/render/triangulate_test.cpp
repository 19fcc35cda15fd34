#include "render/triangulate.h"

#include <gtest/gtest.h>

#include <cmath>

namespace alvinn::render {
namespace {

double signed_area(const std::vector<Point2>& p, const std::array<int, 3>& t) {
  const Point2 &a = p[t[0]], &b = p[t[1]], &c = p[t[2]];
  return 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
}

TEST(Triangulate, ConcaveLShapeKeepsItsArea) {
  // An L of area 3 (three unit squares), clockwise, with a repeated closing point.
  const std::vector<Point2> l{{0, 0}, {0, 2}, {1, 2}, {1, 1}, {2, 1}, {2, 0}, {0, 0}};
  const auto tris = triangulate(l);
  EXPECT_EQ(tris.size(), 4u);
  double area = 0;
  for (const auto& t : tris) {
    EXPECT_GT(signed_area(l, t), 0) << "triangle not counter-clockwise";
    area += signed_area(l, t);
  }
  EXPECT_NEAR(area, 3.0, 1e-12);
}

TEST(Triangulate, TooFewPointsGiveNothing) {
  EXPECT_TRUE(triangulate({}).empty());
  EXPECT_TRUE(triangulate({{0, 0}, {1, 1}, {0, 0}}).empty());
}

TEST(Triangulate, ConvexPolygonGivesNMinusTwoTriangles) {
  std::vector<Point2> hexagon;
  for (int i = 0; i < 6; ++i) hexagon.push_back({std::cos(i * 1.0472), std::sin(i * 1.0472)});
  EXPECT_EQ(triangulate(hexagon).size(), 4u);
}

}  // namespace
}  // namespace alvinn::render
