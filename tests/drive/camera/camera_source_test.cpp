#include "drive/camera/camera_source.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "drive/world/network_build.h"
#include "drive/world/scenario.h"
#include "drive/world/world.h"

namespace alvinn::drive {
namespace {

RoadNetwork straight_two_way_road() {
  RoadNetwork n;
  for (int dir = 0; dir < 2; ++dir) {
    LaneGeometry l;
    l.edge_id = dir == 0 ? "e" : "-e";
    l.id = l.edge_id + "_0";
    l.width_m = 3.5;
    l.shape = dir == 0 ? std::vector<Vec2>{{-50, -1.75}, {300, -1.75}}
                       : std::vector<Vec2>{{300, 1.75}, {-50, 1.75}};
    n.lanes.push_back(l);
  }
  n.min = {-50, -5};
  n.max = {300, 5};
  return n;
}

int changed_pixels(const Frame& a, const Frame& b) {
  int n = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) n += std::abs(a.pixels[i] - b.pixels[i]) > 8;
  return n;
}

TEST(CameraSource, FramesAreTheRetinaAndShowTrafficAhead) {
  CameraSource cam;
  const RoadNetwork road = straight_two_way_road();
  const EgoPose ego{0, -1.75, 0, 10};
  Frame empty, with_car;
  cam.render(road, {}, ego, empty);
  EXPECT_EQ(empty.rows, 30);
  EXPECT_EQ(empty.cols, 32);
  EXPECT_EQ(empty.channels, 1);
  ASSERT_EQ(empty.pixels.size(), 960u);
  VehicleState car;
  car.x = 16;  // centre 16 m ahead of the rear axle, in the ego lane
  car.y = -1.75;
  car.rgba = 0xff0000ffu;
  cam.render(road, {car}, ego, with_car);
  EXPECT_GE(changed_pixels(empty, with_car), 6);
  // The same car in the oncoming lane changes the left half of the image only.
  car.y = 1.75;
  Frame oncoming;
  cam.render(road, {car}, ego, oncoming);
  int left = 0, right = 0;
  for (int r = 0; r < 30; ++r) {
    for (int c = 0; c < 32; ++c) {
      const bool d = std::abs(oncoming.pixels[r * 32 + c] - empty.pixels[r * 32 + c]) > 8;
      (c < 16 ? left : right) += d;
    }
  }
  EXPECT_GT(left, 0);
  EXPECT_EQ(right, 0);
}

TEST(CameraSource, RgbCameraGivesThreeChannels) {
  render::CameraConfig c;
  c.colour = render::ColourMode::kRgb;
  CameraSource cam(c);
  Frame f;
  cam.render(straight_two_way_road(), {}, EgoPose{0, -1.75, 0, 0}, f);
  EXPECT_EQ(f.channels, 3);
  EXPECT_EQ(f.pixels.size(), 30u * 32u * 3u);
}

TEST(CameraSource, RendersABuiltinScenarioThroughRealSumo) {
  const auto dir = std::filesystem::path(ALVINN_BINARY_DIR) / "tests_tmp" / "camera_source";
  std::filesystem::create_directories(dir);
  const Scenario sc = convert_network(materialize_builtin("oval", dir.string()), dir.string());
  World world(sc, WorldOptions{});
  const RoadNetwork& net = world.road_network();
  const LaneGeometry* lane = nullptr;
  for (const auto& l : net.lanes) {
    if (!l.internal && l.shape.size() >= 2 && (!lane || l.length_m > lane->length_m)) lane = &l;
  }
  ASSERT_NE(lane, nullptr);
  const Vec2 a = lane->shape[0], b = lane->shape[1];
  const EgoPose ego{a.x, a.y, std::atan2(b.y - a.y, b.x - a.x), 0};

  CameraSource cam;
  Frame f;
  cam.render(world, ego, f);
  ASSERT_EQ(f.pixels.size(), 960u);
  // Standing on the lane centre: the bottom-centre pixel is road, darker than the sky.
  EXPECT_LT(f.pixels[29 * 32 + 16] + 60, f.pixels[0 * 32 + 16]);
  EXPECT_FALSE(cam.scene().markings.empty());
  EXPECT_FALSE(cam.scene().roads.empty());
}

}  // namespace
}  // namespace alvinn::drive
