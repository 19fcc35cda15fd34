// Golden image of a fixed small scene. The reference tests/data/render/golden_left_curve.png
// was produced by this test: it writes its actual frame (enlarged 1:1, gray PNG) to
//   <build>/tests_tmp/render_golden/golden_left_curve.png
// and the reference was copied from there once:
//   ctest --test-dir <build> -R Golden; cp <build>/tests_tmp/render_golden/*.png tests/data/render/
// Regenerate only when the renderer's look changes on purpose, and look at the new image.

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "render/camera_renderer.h"
#include "tests/render/test_scenes.h"

namespace alvinn::render {
namespace {

TEST(Golden, LeftCurveWithCarMatchesReference) {
  CameraRenderer cam{CameraConfig{}};
  cam.set_scene(testing::road_scene(+1));
  std::vector<std::uint8_t> f(cam.frame_bytes());
  cam.render(-8, -1.75, 0, {{testing::car_ahead(18)}}, f);
  const cv::Mat actual(30, 32, CV_8UC1, f.data());

  const auto dir = std::filesystem::path(ALVINN_BINARY_DIR) / "tests_tmp" / "render_golden";
  std::filesystem::create_directories(dir);
  cv::imwrite((dir / "golden_left_curve.png").string(), actual);

  const std::string ref_path =
      std::string(ALVINN_SOURCE_DIR) + "/tests/data/render/golden_left_curve.png";
  const cv::Mat ref = cv::imread(ref_path, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(ref.empty()) << "missing " << ref_path;
  ASSERT_EQ(ref.rows, 30);
  ASSERT_EQ(ref.cols, 32);
  // Tolerances allow for llvmpipe on another CPU (different SIMD paths round differently)
  // but catch any change of geometry, colours or camera.
  double sum = 0;
  int far_off = 0;
  for (int r = 0; r < 30; ++r) {
    for (int c = 0; c < 32; ++c) {
      const int d = std::abs(int(ref.at<std::uint8_t>(r, c)) - int(actual.at<std::uint8_t>(r, c)));
      sum += d;
      far_off += d > 16;
    }
  }
  EXPECT_LT(sum / 960.0, 1.5);
  EXPECT_LE(far_off, 10);
}

}  // namespace
}  // namespace alvinn::render
