#include "render/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "common/error.h"

namespace alvinn::render {
namespace {

TEST(CameraConfig, DefaultsAreAlvinnsRetina) {
  const CameraConfig c;
  EXPECT_EQ(c.rows, 30);
  EXPECT_EQ(c.cols, 32);
  EXPECT_EQ(c.supersample, 3);
  EXPECT_EQ(c.colour, ColourMode::kGray);
  EXPECT_NEAR(c.height_m, 1.5, 1e-12);
  EXPECT_GE(c.pitch_down_deg, 10);
  EXPECT_LE(c.pitch_down_deg, 15);
  EXPECT_TRUE(problems(c).empty());
}

TEST(CameraConfig, ValidationReportsEveryProblemAtOnce) {
  CameraConfig c;
  c.rows = 0;
  c.hfov_deg = 400;
  c.supersample = 0;
  EXPECT_EQ(problems(c).size(), 3u);
  try {
    validate(c, "scenario.toml [camera]");
    FAIL();
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("scenario.toml [camera]"), std::string::npos);
    EXPECT_NE(msg.find("rows"), std::string::npos);
    EXPECT_NE(msg.find("hfov_deg"), std::string::npos);
    EXPECT_NE(msg.find("supersample"), std::string::npos);
  }
}

TEST(CameraConfig, ColourModesParse) {
  EXPECT_EQ(parse_colour_mode("gray", "x"), ColourMode::kGray);
  EXPECT_EQ(parse_colour_mode("rgb", "x"), ColourMode::kRgb);
  EXPECT_EQ(parse_colour_mode("blue", "x"), ColourMode::kBlue);
  EXPECT_THROW(parse_colour_mode("sepia", "x"), Error);
  EXPECT_EQ(channels(ColourMode::kRgb), 3);
  EXPECT_EQ(channels(ColourMode::kBlue), 1);
}

TEST(CameraConfig, MountOffsetFollowsHeading) {
  CameraConfig c;
  c.forward_m = 2;
  c.left_m = 0.5;
  const CameraPose p = mount(c, 10, 20, std::acos(-1.0) / 2, 0.1, 0.01);
  EXPECT_NEAR(p.x, 10 - 0.5, 1e-12);
  EXPECT_NEAR(p.y, 20 + 2, 1e-12);
  EXPECT_NEAR(p.z, 1.6, 1e-12);
  EXPECT_NEAR(p.pitch_down_rad, 12 * std::acos(-1.0) / 180 + 0.01, 1e-12);
}

}  // namespace
}  // namespace alvinn::render
