#pragma once
// Helpers shared by the datasets tests: a synthetic episode with recognisable contents
// and a fresh temporary folder per test.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "datasets/episode.h"

namespace alvinn::datasets::testing {

// A deterministic episode of `steps` steps: frame i pixel (r, c) = (i*7 + r*32 + c) % 251,
// curvature a sine, bins derived from it, a road map of two lanes and traffic boxes.
inline Episode make_episode(size_t steps, uint64_t seed = 3, bool extras = true) {
  Episode e;
  e.scenario = "test-ring";
  e.seed = seed;
  e.dagger_iteration = 2;
  e.beta = 0.5;
  e.camera_json = R"({"fov_deg": 60, "height_m": 1.2})";
  e.program_version = "test";
  e.control_rate_hz = 10.0;
  std::vector<uint8_t> frame(e.frame_bytes());
  std::vector<float> output(size_t(e.bins.count));
  for (size_t i = 0; i < steps; ++i) {
    for (int r = 0; r < e.rows; ++r)
      for (int c = 0; c < e.cols; ++c)
        frame[size_t(r) * e.cols + c] = uint8_t((i * 7 + size_t(r) * 32 + size_t(c)) % 251);
    Step s;
    s.time_s = 0.1 * double(i);
    // Within the bin range whatever its default: 0.8 of kappa_max at the peaks.
    s.expert_curvature_per_m = 0.8 * e.bins.kappa_max_per_m * std::sin(0.05 * double(i + seed));
    s.expert_bin = int32_t(std::lround((s.expert_curvature_per_m / e.bins.kappa_max_per_m + 1) *
                                       0.5 * (e.bins.count - 1)));
    s.driver_curvature_per_m = s.expert_curvature_per_m * 0.9;
    s.driver_is_expert = i % 3 == 0;
    s.x_m = 100.0 + double(i);
    s.y_m = -50.0 + 0.5 * double(i);
    s.heading_rad = 0.01 * double(i);
    s.speed_mps = 8.0;
    s.lateral_offset_m = 0.2 * std::cos(0.1 * double(i));
    s.heading_error_rad = 0.02;
    s.intervention = i == steps / 2;
    s.command = static_cast<uint8_t>((i / 10) % kCommandCount);  // runs of 10 steps each
    for (int b = 0; b < e.bins.count; ++b)
      output[size_t(b)] = float(std::exp(-0.5 * std::pow(b - s.expert_bin, 2)));
    e.append(s, frame, extras ? std::span<const float>(output) : std::span<const float>());
  }
  if (extras && steps > 0) {
    for (size_t k = 0; k < 3; ++k) {
      e.recovery.frames.insert(e.recovery.frames.end(), e.frame(k), e.frame(k) + e.frame_bytes());
      e.recovery.expert_curvature_per_m.push_back(0.01 * double(k + 1));
      e.recovery.expert_bin.push_back(16 + int32_t(k));
      e.recovery.shift_m.push_back(0.5 * double(k));
      e.recovery.yaw_rad.push_back(-0.05);
      e.recovery.source_step.push_back(int32_t(k));
    }
    e.map.points_xy_m = {90, -55, 200, -55, 200, 10, 90, -52, 200, -52};
    e.map.lane_offsets = {0, 3, 5};
    e.map.lane_widths_m = {3.2, 3.5};
    e.traffic.offsets.push_back(0);
    for (size_t i = 0; i < steps; ++i) {
      for (int k = 0; k < int(i % 3); ++k)
        e.traffic.boxes.insert(e.traffic.boxes.end(),
                               {110.0 + double(i) + 8 * k, -50.0 + 0.5 * double(i), 0.0, 4.5, 1.8});
      e.traffic.offsets.push_back(int32_t(e.traffic.boxes.size() / 5));
    }
  }
  return e;
}

// A fresh, empty folder under the system temp dir, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("alvinn-datasets-" + std::to_string(::getpid()) + "-" + info->test_suite_name() + "-" +
             info->name());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace alvinn::datasets::testing
