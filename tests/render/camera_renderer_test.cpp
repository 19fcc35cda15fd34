#include "render/camera_renderer.h"

#include <gtest/gtest.h>

#include <thread>

#include "common/error.h"
#include "tests/render/test_scenes.h"

namespace alvinn::render {
namespace {

using testing::car_ahead;
using testing::mean_abs_diff;
using testing::road_scene;

// The ego: rear axle at (-1, -1.75) heading +x, so the curve starts just ahead of the lens.
constexpr double kEgoX = -1, kEgoY = -1.75;

std::vector<std::uint8_t> frame(int sign, std::vector<VehicleInstance> vehicles = {},
                                CameraConfig config = {}, Appearance look = {}) {
  CameraRenderer cam(config);
  cam.set_scene(road_scene(sign), look);
  std::vector<std::uint8_t> out(cam.frame_bytes());
  cam.render(kEgoX, kEgoY, 0, vehicles, out);
  return out;
}

// Mean column of the road pixels (darker than `threshold`) in rows [r0, r1).
double road_centroid(const std::vector<std::uint8_t>& f, int r0, int r1, int threshold) {
  double sum = 0, n = 0;
  for (int r = r0; r < r1; ++r) {
    for (int c = 0; c < 32; ++c) {
      if (f[r * 32 + c] < threshold) sum += c, n += 1;
    }
  }
  return n > 0 ? sum / n : -1;
}

TEST(CameraRenderer, FrameHasSkyAboveAndStructuredGroundBelow) {
  const auto f = frame(0);
  ASSERT_EQ(f.size(), 30u * 32u);
  // Sky (bright, uniform) at the top, ground (darker) at the bottom.
  double top = 0, bottom = 0;
  for (int c = 0; c < 32; ++c) top += f[c], bottom += f[29 * 32 + c];
  EXPECT_GT(top / 32, 150);
  EXPECT_LT(bottom / 32, top / 32 - 40);
  // A row just below the horizon holds road (dark), grass and paint: not a constant.
  int lo = 255, hi = 0;
  for (int c = 0; c < 32; ++c)
    lo = std::min<int>(lo, f[12 * 32 + c]), hi = std::max<int>(hi, f[12 * 32 + c]);
  EXPECT_GT(hi - lo, 40);
}

TEST(CameraRenderer, LeftCurveLiesLeftOfRightCurve) {
  const auto left = frame(+1), right = frame(-1), straight = frame(0);
  // Rows just below the horizon (row ~9) see the road 10-40 m ahead, where it bends.
  const double cl = road_centroid(left, 9, 14, 60), cr = road_centroid(right, 9, 14, 60),
               cs = road_centroid(straight, 9, 14, 60);
  ASSERT_GE(cl, 0);
  ASSERT_GE(cr, 0);
  EXPECT_LT(cl + 1.5, cs);
  EXPECT_GT(cr - 1.5, cs);
  EXPECT_LT(cl + 5, cr);
}

TEST(CameraRenderer, VehicleAheadChangesTheCentreOfTheFrame) {
  const auto empty = frame(0), with_car = frame(0, {car_ahead(15)});
  // Only the region around the image centre may change; the edges stay as they were.
  int centre_changed = 0, edge_changed = 0;
  for (int r = 0; r < 30; ++r) {
    for (int c = 0; c < 32; ++c) {
      const bool changed = std::abs(int(empty[r * 32 + c]) - int(with_car[r * 32 + c])) > 8;
      if (c >= 10 && c < 22 && r >= 6 && r < 22) centre_changed += changed;
      if (c < 4 || c >= 28) edge_changed += changed;
    }
  }
  EXPECT_GE(centre_changed, 6);
  EXPECT_EQ(edge_changed, 0);
  // A car behind the camera is invisible.
  EXPECT_EQ(frame(0, {car_ahead(-15)}), empty);
}

TEST(CameraRenderer, RepeatedRendersAreIdentical) {
  CameraRenderer cam{CameraConfig{}};
  cam.set_scene(road_scene(+1));
  std::vector<std::uint8_t> a(cam.frame_bytes()), b(cam.frame_bytes());
  const std::vector<VehicleInstance> cars{car_ahead(12), car_ahead(30)};
  cam.render(kEgoX, kEgoY, 0.05, cars, a);
  cam.render(kEgoX + 3, kEgoY, -0.2, {}, b);  // something else in between
  cam.render(kEgoX, kEgoY, 0.05, cars, b);
  EXPECT_EQ(a, b);
}

TEST(CameraRenderer, TwoThreadsWithOwnContextsRenderTheSameFrames) {
  const auto reference = frame(-1, {car_ahead(20)});
  std::vector<std::uint8_t> out[2];
  auto work = [&](int i) {
    CameraRenderer cam{CameraConfig{}};
    cam.set_scene(road_scene(-1));
    out[i].resize(cam.frame_bytes());
    for (int k = 0; k < 50; ++k) cam.render(kEgoX, kEgoY, 0, {{car_ahead(20)}}, out[i]);
  };
  std::thread t0(work, 0), t1(work, 1);
  t0.join();
  t1.join();
  EXPECT_EQ(out[0], reference);
  EXPECT_EQ(out[1], reference);
}

TEST(CameraRenderer, TwoCamerasOnOneThreadDoNotDisturbEachOther) {
  CameraRenderer a{CameraConfig{}}, b{CameraConfig{}};
  a.set_scene(road_scene(+1));
  b.set_scene(road_scene(-1));
  std::vector<std::uint8_t> fa(a.frame_bytes()), fb(b.frame_bytes());
  a.render(kEgoX, kEgoY, 0, {}, fa);
  b.render(kEgoX, kEgoY, 0, {}, fb);
  EXPECT_EQ(fa, frame(+1));
  EXPECT_EQ(fb, frame(-1));
}

TEST(CameraRenderer, ColourModesAgreeWithEachOther) {
  CameraConfig rgb_cfg, blue_cfg;
  rgb_cfg.colour = ColourMode::kRgb;
  blue_cfg.colour = ColourMode::kBlue;
  const auto rgb = frame(+1, {car_ahead()}, rgb_cfg);
  const auto blue = frame(+1, {car_ahead()}, blue_cfg);
  ASSERT_EQ(rgb.size(), 30u * 32u * 3u);
  ASSERT_EQ(blue.size(), 30u * 32u);
  int max_diff = 0;
  for (std::size_t i = 0; i < blue.size(); ++i)
    max_diff = std::max(max_diff, std::abs(int(blue[i]) - int(rgb[3 * i + 2])));
  EXPECT_LE(max_diff, 1);  // area averaging commutes with picking a channel, up to rounding
  // The sky is bluer than it is red.
  EXPECT_GT(rgb[2], rgb[0] + 20);
}

TEST(CameraRenderer, SupersamplingFactorOneStillGivesTheRetina) {
  CameraConfig direct;
  direct.supersample = 1;
  const auto a = frame(0, {}, direct), b = frame(0);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_LT(mean_abs_diff(a, b), 12);  // same picture, different aliasing
}

TEST(CameraRenderer, RandomisedAppearanceChangesTheFrameButNotItsLayout) {
  AppearanceRandomisation on;
  on.enabled = true;
  const auto nominal = frame(+1);
  const auto shifted = frame(+1, {}, {}, sample_appearance(on, 3));
  EXPECT_GT(mean_abs_diff(nominal, shifted), 2);
  EXPECT_EQ(frame(+1, {}, {}, sample_appearance(on, 3)), shifted);
}

TEST(CameraRenderer, InvalidConfigThrowsBeforeMakingAContext) {
  CameraConfig bad;
  bad.rows = 0;
  EXPECT_THROW(CameraRenderer{bad}, Error);
}

TEST(BirdsEyeRenderer, RoadRunsThroughTheCentreOfTheMap) {
  BirdsEyeRenderer bev(64, 48);
  bev.set_scene(road_scene(0));
  std::vector<std::uint8_t> rgb(64 * 48 * 3);
  bev.render({0, 0}, 64, {}, rgb);
  auto green_minus_red = [&](int r, int c) {
    const std::uint8_t* p = &rgb[(r * 64 + c) * 3];
    return int(p[1]) - int(p[0]);
  };
  EXPECT_LT(std::abs(green_minus_red(24, 32)), 10);  // grey road on the x axis
  EXPECT_GT(green_minus_red(2, 32), 20);             // green grass to the north
  EXPECT_GT(green_minus_red(45, 32), 20);            // and to the south
}

}  // namespace
}  // namespace alvinn::render
