// Video export throughput (datasets/video_export.h) on a synthetic 600-step episode at the
// default layout, per stage: composing only (CPU time of this thread), and whole exports
// (compose + encode + write + rename) with OpenCV 4.6's VideoWriter (avc1 = x264 "medium",
// the only preset it can use; mp4v) and with our H264Writer at each x264 preset. Every case
// runs `reps` times and keeps the best wall time (load only ever slows a run); CPU is the
// whole process's (x264 runs its own threads), so CPU ms/frame is the load-independent
// cost. Also prints file size and the mean PSNR of the decoded frames against the composed
// ones. Usage: alvinn_video_bench [steps=600] [reps=3]. Videos go to a temporary folder.

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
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
  std::vector<float> out(size_t(e.bins.count));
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
    for (int b = 0; b < e.bins.count; ++b) out[size_t(b)] = float(std::exp(-0.5 * (b - 22) * (b - 22)));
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

double cpu_seconds(clockid_t clock) {
  timespec t{};
  clock_gettime(clock, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

struct Timing {
  double wall_s = 1e300;  // best of the repetitions
  double cpu_s = 1e300;   // process CPU of that best run
};

template <class F>
Timing best_of(int reps, F&& run) {
  Timing best;
  for (int r = 0; r < reps; ++r) {
    const double c0 = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID);
    const auto t0 = Clock::now();
    run();
    const double wall = seconds_since(t0);
    if (wall < best.wall_s) best = {wall, cpu_seconds(CLOCK_PROCESS_CPUTIME_ID) - c0};
  }
  return best;
}

// Mean PSNR [dB] of the decoded video against the composed frames.
double mean_psnr(const datasets::Episode& e, const std::filesystem::path& file,
                 const datasets::VideoOptions& o) {
  datasets::FrameSource src(e, o);
  cv::VideoCapture cap(file.string(), cv::CAP_FFMPEG);
  cv::Mat got, want;
  double sum = 0;
  size_t n = 0;
  for (size_t i = src.first(); i < src.last() && cap.read(got); ++i, ++n) {
    src.compose(i, want);
    sum += std::min(99.0, cv::PSNR(got, want));
  }
  return n ? sum / double(n) : 0.0;
}

// The "before" path: OpenCV's VideoWriter (x264 at "medium" for avc1).
void opencv_export(const datasets::Episode& e, const std::filesystem::path& out,
                   const std::string& fourcc) {
  datasets::FrameSource src(e, {});
  cv::VideoWriter w(out.string(), cv::CAP_FFMPEG,
                    cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]),
                    e.control_rate_hz, src.size(), true);
  cv::Mat f;
  for (size_t i = src.first(); i < src.last(); ++i) {
    src.compose(i, f);
    w.write(f);
  }
  w.release();
}

void report(const char* what, const Timing& t, size_t frames, const std::filesystem::path& file,
            double psnr) {
  std::printf("%-34s %8.0f frames/s  %6.2f CPU ms/frame  %8.0f kB  %5.1f dB\n", what,
              double(frames) / t.wall_s, 1e3 * t.cpu_s / double(frames),
              double(std::filesystem::file_size(file)) / 1e3, psnr);
}

}  // namespace

int main(int argc, char** argv) {
  const size_t steps = argc > 1 ? size_t(std::atol(argv[1])) : 600;
  const int reps = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  const datasets::Episode e = ring_episode(steps);
  const auto dir =
      std::filesystem::temp_directory_path() / ("alvinn-video-bench-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);

  datasets::VideoComposer composer(e, {});
  cv::Mat frame;
  composer.compose(0, frame);
  double compose_cpu = 1e300, compose_wall = 1e300;
  for (int r = 0; r < reps; ++r) {
    datasets::VideoComposer c(e, {});
    const double c0 = cpu_seconds(CLOCK_THREAD_CPUTIME_ID);
    const auto t0 = Clock::now();
    for (size_t i = 0; i < steps; ++i) c.compose(i, frame);
    compose_wall = std::min(compose_wall, seconds_since(t0));
    compose_cpu = std::min(compose_cpu, cpu_seconds(CLOCK_THREAD_CPUTIME_ID) - c0);
  }
  std::printf("default layout %dx%d, %zu steps, best of %d\n", composer.size().width,
              composer.size().height, steps, reps);
  std::printf("%-34s %8.0f frames/s  %6.2f CPU ms/frame\n", "compose only",
              double(steps) / compose_wall, 1e3 * compose_cpu / double(steps));

  const datasets::VideoOptions defaults;
  for (const char* fourcc : {"avc1", "mp4v"}) {
    const auto file = dir / (std::string("opencv-") + fourcc + ".mp4");
    const Timing t = best_of(reps, [&] { opencv_export(e, file, fourcc); });
    const std::string what = std::string("OpenCV VideoWriter ") + fourcc +
                             (std::string(fourcc) == "avc1" ? " (medium)" : "");
    report(what.c_str(), t, steps, file, mean_psnr(e, file, defaults));
  }
  for (const char* preset : {"medium", "faster", "veryfast", "superfast", "ultrafast"}) {
    datasets::VideoOptions o;
    o.preset = preset;
    const auto file = dir / (std::string("h264-") + preset + ".mp4");
    const Timing t = best_of(reps, [&] { datasets::export_video(e, file, o); });
    const std::string what = std::string("export_video avc1 ") + preset +
                             (o.preset == defaults.preset ? " (default)" : "");
    report(what.c_str(), t, steps, file, mean_psnr(e, file, o));
  }
  {
    datasets::VideoOptions o;
    o.compose_ahead = false;
    const auto file = dir / "h264-one-thread.mp4";
    const Timing t = best_of(reps, [&] { datasets::export_video(e, file, o); });
    const std::string what = "export_video avc1 " + o.preset + ", compose inline";
    report(what.c_str(), t, steps, file, mean_psnr(e, file, o));
  }
  std::filesystem::remove_all(dir);
  return 0;
}
