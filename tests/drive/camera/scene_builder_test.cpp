#include "drive/camera/scene_builder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/error.h"

namespace alvinn::drive {
namespace {

LaneGeometry lane(const std::string& edge, int index, double y, double x0, double x1,
                  bool internal = false) {
  LaneGeometry l;
  l.edge_id = edge;
  l.id = edge + "_" + std::to_string(index);
  l.index = index;
  l.shape = {{x0, y}, {0.5 * (x0 + x1), y}, {x1, y}};
  l.width_m = 3.2;
  l.internal = internal;
  return l;
}

// A two-way road along x: edge "e" (2 lanes, +x) and its opposite "-e" (1 lane, -x), plus
// one junction-internal lane and a square junction.
RoadNetwork two_way_road() {
  RoadNetwork n;
  n.lanes.push_back(lane("e", 0, -4.8, 0, 100));
  n.lanes.push_back(lane("e", 1, -1.6, 0, 100));
  n.lanes.push_back(lane("-e", 0, 1.6, 100, 0));
  n.lanes.push_back(lane(":j", 0, -1.6, 100, 110, /*internal=*/true));
  n.junctions.push_back({"j", {{100, -7}, {110, -7}, {110, 7}, {100, 7}}});
  n.min = {0, -7};
  n.max = {110, 7};
  return n;
}

// Returns the y of a straight marking along x (all points share it), or NaN.
double marking_y(const render::Marking& m) {
  for (const auto& p : m.line) {
    if (std::abs(p.y - m.line.front().y) > 1e-9) return std::nan("");
  }
  return m.line.front().y;
}

TEST(SceneBuilder, TwoWayRoadGetsEdgesSeparatorAndOneCentreLine) {
  const render::Scene s = SceneBuilder().build_static(two_way_road());
  EXPECT_EQ(s.roads.size(), 4u);  // internal lane paved too
  EXPECT_EQ(s.junctions.size(), 1u);
  ASSERT_EQ(s.markings.size(), 4u);
  int solid = 0, dashed = 0, centre = 0;
  for (const auto& m : s.markings) {
    const double y = marking_y(m);
    switch (m.kind) {
      case render::MarkingKind::kSolid:
        ++solid;
        EXPECT_TRUE(std::abs(y + 6.25) < 1e-9 || std::abs(y - 3.05) < 1e-9) << y;
        break;
      case render::MarkingKind::kDashed:
        ++dashed;
        EXPECT_NEAR(y, -3.2, 1e-9);
        break;
      case render::MarkingKind::kCentre:
        ++centre;
        EXPECT_NEAR(y, 0.0, 1e-9);
        break;
    }
  }
  EXPECT_EQ(solid, 2);
  EXPECT_EQ(dashed, 1);
  EXPECT_EQ(centre, 1);
  for (const auto& m : s.markings) {
    for (const auto& p : m.line) EXPECT_LE(p.x, 100.0 + 1e-9) << "marking inside the junction";
  }
}

TEST(SceneBuilder, OneWayRoadHasTwoEdgeLinesAndNoCentreLine) {
  RoadNetwork n;
  n.lanes.push_back(lane("f", 0, 0, 0, 50));
  const render::Scene s = SceneBuilder().build_static(n);
  ASSERT_EQ(s.markings.size(), 2u);
  for (const auto& m : s.markings) EXPECT_EQ(m.kind, render::MarkingKind::kSolid);
}

TEST(SceneBuilder, VehiclesKeepPoseSizeAndSumoColour) {
  VehicleState v;
  v.type = "car";
  v.x = 3;
  v.y = -4;
  v.heading_rad = 0.5;
  v.length_m = 7;
  v.width_m = 2.5;
  v.height_m = 3;
  v.rgba = 0xff0080ffu;  // SUMO packs 0xAABBGGRR: r = 255, g = 128, b = 0
  std::vector<render::VehicleInstance> out;
  SceneBuilder().vehicles({v, v}, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].mesh, 0);
  EXPECT_DOUBLE_EQ(out[0].x, 3);
  EXPECT_DOUBLE_EQ(out[0].y, -4);
  EXPECT_DOUBLE_EQ(out[0].heading_rad, 0.5);
  EXPECT_DOUBLE_EQ(out[0].length_m, 7);
  EXPECT_DOUBLE_EQ(out[0].width_m, 2.5);
  EXPECT_DOUBLE_EQ(out[0].height_m, 3);
  EXPECT_FLOAT_EQ(out[0].colour[0], 1.0f);
  EXPECT_NEAR(out[0].colour[1], 128 / 255.0f, 1e-6);
  EXPECT_FLOAT_EQ(out[0].colour[2], 0.0f);
}

TEST(SceneBuilder, UserMeshDrawsItsVehicleType) {
  const auto dir = std::filesystem::path(ALVINN_BINARY_DIR) / "tests_tmp" / "scene_builder";
  std::filesystem::create_directories(dir);
  const auto file = (dir / "truck.obj").string();
  {
    std::ofstream out(file);
    out << "v 0 0 0\nv 2 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n";
  }
  SceneOptions o;
  o.type_meshes["truck"] = file;
  const SceneBuilder b(o);
  VehicleState car, truck;
  car.type = "passenger";
  truck.type = "truck";
  std::vector<render::VehicleInstance> out;
  b.vehicles({car, truck}, out);
  EXPECT_EQ(out[0].mesh, 0);
  EXPECT_EQ(out[1].mesh, 1);
  const render::Scene s = b.build_static(two_way_road());
  ASSERT_EQ(s.meshes.size(), 2u);
  EXPECT_EQ(s.meshes[1].source, file);
  EXPECT_EQ(s.meshes[1].triangle_count(), 4);
}

TEST(SceneBuilder, MissingUserMeshNamesTheFile) {
  SceneOptions o;
  o.type_meshes["bus"] = "/nonexistent/bus.glb";
  try {
    SceneBuilder b(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/bus.glb"), std::string::npos);
  }
}

}  // namespace
}  // namespace alvinn::drive
