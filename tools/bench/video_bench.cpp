// Video export throughput (datasets/video_export.h) on a synthetic 600-step episode at the
// default layout: composing only, and composing + encoding + writing with H.264 (avc1)
// and MPEG-4 Part 2 (mp4v); plus the camera view alone at 320x300 (scale 10), the size
// that ../shared/FACTS.md quotes for avc1, and the default layout at scale 4. Usage:
// alvinn_video_bench [steps=600] Results (frames/s) go to stdout; the videos are written to a
// temporary folder.

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "datasets/video_export.h"

namespace {

using namespace alvinn;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One lap of a 60 m ring road with 12 other cars, a moving camera pattern and a network
// output hump per step: everything the composer draws.
datasets::Episode ring_episode(size_t steps) {
  datasets::Episode e;
  e.scenario = "bench-ring";
  const double r = 60.0;
  for (int k = 0; k <= 72; ++k) {
    e.map.points_xy_m.push_back(r * std::cos(k * M_PI / 36));
    e.map.points_xy_m.push_back(r * std::sin(k * M_PI / 36));
  }
  e.map.lane_offsets = {0, 73};
  e.map.lane_widths_m = {3.5};
  std::vector<uint8_t> frame(e.frame_bytes());
  std::vector<float> out(size_t(e.bins.n));
  e.traffic.offsets.push_back(0);
  for (size_t i = 0; i < steps; ++i) {
    const double a = 2 * M_PI * double(i) / double(steps);
    for (int y = 0; y < e.rows; ++y)
      for (int x = 0; x < e.cols; ++x)
        frame[size_t(y) * e.cols + x] = uint8_t(y < 12 ? 200 : (x * 8 + int(i)) % 160);
    datasets::Step s;
    s.time_s = 0.1 * double(i);
    s.expert_curvature_per_m = 1.0 / r;
    s.expert_bin = 22;
    s.driver_curvature_per_m = 1.0 / r + 0.002 * std::sin(double(i));
    s.driver_is_expert = i % 4 == 0;
    s.x_m = r * std::cos(a);
    s.y_m = r * std::sin(a);
    s.heading_rad = a + M_PI / 2;
    s.speed_mps = 2 * M_PI * r / (0.1 * double(steps));
    s.intervention = i % 150 == 149;
    for (int b = 0; b < e.bins.n; ++b) out[size_t(b)] = float(std::exp(-0.5 * (b - 22) * (b - 22)));
    e.append(s, frame, out);
    for (int k = 0; k < 12; ++k) {
      const double ak = a + 0.4 + 0.45 * k;
      e.traffic.boxes.insert(e.traffic.boxes.end(),
                             {r * std::cos(ak), r * std::sin(ak), ak + M_PI / 2, 4.5, 1.8});
    }
    e.traffic.offsets.push_back(int32_t(e.traffic.boxes.size() / 5));
  }
  return e;
}

double export_fps(const datasets::Episode& e, const std::filesystem::path& out,
                  const datasets::VideoOptions& o, cv::Size* size) {
  const auto t0 = Clock::now();
  const auto st = datasets::export_video(e, out, o);
  const double s = seconds_since(t0);
  *size = st.size;
  return double(st.frames) / s;
}

}  // namespace

int main(int argc, char** argv) {
  const size_t steps = argc > 1 ? size_t(std::atol(argv[1])) : 600;
  const datasets::Episode e = ring_episode(steps);
  const auto dir =
      std::filesystem::temp_directory_path() / ("alvinn-video-bench-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);

  datasets::VideoComposer composer(e, {});
  cv::Mat frame;
  composer.compose(0, frame);
  auto t0 = Clock::now();
  for (size_t i = 0; i < steps; ++i) composer.compose(i, frame);
  const double compose_fps = double(steps) / seconds_since(t0);
  std::printf("default layout %dx%d, %zu steps\n", composer.size().width, composer.size().height,
              steps);
  std::printf("compose only            %8.0f frames/s\n", compose_fps);

  cv::Size size;
  datasets::VideoOptions o;
  std::printf("export avc1 (H.264)     %8.0f frames/s\n", export_fps(e, dir / "a.mp4", o, &size));
  o.fourcc = "mp4v";
  std::printf("export mp4v             %8.0f frames/s\n", export_fps(e, dir / "m.mp4", o, &size));
  o.fourcc = "avc1";
  o.layout.scale = 4;
  std::printf("export avc1 at scale 4  %8.0f frames/s at ", export_fps(e, dir / "4.mp4", o, &size));
  std::printf("%dx%d\n", size.width, size.height);
  o.layout = {10, false, false, false};
  const double small = export_fps(e, dir / "s.mp4", o, &size);
  std::printf("export avc1 camera only %8.0f frames/s at %dx%d\n", small, size.width, size.height);
  std::filesystem::remove_all(dir);
  return 0;
}
