// Render throughput of the ego camera (30x32, 3x supersampling, gray) on the built-in oval
// scenario with 50 vehicles of traffic: frames/s on one thread, on two threads with their
// own OSMesa contexts, and the closed loop (SUMO step + scene update + render + readout).
// Usage: alvinn_render_bench [frames_per_thread=4000] [closed_loop_steps=3000]
// LP_NUM_THREADS defaults to 0 (set by the render context); results go to stdout.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "drive/camera_source.h"
#include "drive/path.h"
#include "drive/route_planner.h"
#include "drive/scenario.h"
#include "drive/world.h"

namespace {

using namespace alvinn;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// CPU seconds used by the calling thread: per-core rates that hold on a loaded machine.
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Renders `frames` frames driving along `path` among the frozen `traffic`; returns seconds.
double render_run(const drive::RoadNetwork& net, const std::vector<drive::VehicleState>& traffic,
                  const drive::Path& path, int frames, std::uint64_t* checksum, double* cpu_s) {
  drive::CameraSource cam;
  drive::Frame f;
  cam.render(net, traffic, {path.point_at(0).x, path.point_at(0).y, path.heading_at(0), 0}, f);
  std::uint64_t sum = 0;
  const double c0 = thread_cpu_s();
  const auto t0 = Clock::now();
  for (int i = 0; i < frames; ++i) {
    const double s = std::fmod(1.3 * i, path.length_m());
    const drive::Vec2 p = path.point_at(s);
    cam.render(net, traffic, {p.x, p.y, path.heading_at(s), 13}, f);
    sum += f.pixels[(i * 7) % f.pixels.size()];
  }
  const double t = seconds_since(t0);
  *cpu_s = thread_cpu_s() - c0;
  *checksum = sum;
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 4000;
  const int steps = argc > 2 ? std::atoi(argv[2]) : 3000;
  setenv("SUMO_HOME", "/usr/share/sumo", 0);
  const auto dir =
      std::filesystem::temp_directory_path() / ("alvinn_render_bench_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  try {
    const drive::Scenario sc =
        drive::build_network(drive::materialize_builtin("oval", dir.string()), dir.string());
    drive::World world(sc, drive::WorldOptions{});
    const auto route = drive::repeat_route(world.graph(), sc.ego_route, sc.ego_loop, 20000);
    const drive::Path path = drive::route_path(world.graph(), route, sc.ego_lane);
    world.add_ego(route, sc.ego_lane);
    world.set_traffic(50);
    world.step();

    // Warm up the traffic so that it spreads over the network, driving the ego along.
    double s = 0;
    auto pose_at = [&](double s_m) {
      const drive::Vec2 p = path.point_at(s_m);
      return drive::EgoPose{p.x, p.y, path.heading_at(s_m), 13.0};
    };
    for (int i = 0; i < 600; ++i) {
      s += 1.3;
      world.set_ego(pose_at(s));
      world.step();
    }
    const auto traffic = world.vehicles();
    std::printf("scenario oval: %zu lanes, %zu traffic vehicles, route %.0f m\n",
                world.road_network().lanes.size(), traffic.size(), path.length_m());

    std::uint64_t c1 = 0, c2a = 0, c2b = 0;
    double cpu1 = 0, cpu2a = 0, cpu2b = 0;
    const double t1 = render_run(world.road_network(), traffic, path, frames, &c1, &cpu1);
    const double fps1 = frames / t1;
    double t2a = 0, t2b = 0;
    std::thread a(
        [&] { t2a = render_run(world.road_network(), traffic, path, frames, &c2a, &cpu2a); });
    std::thread b(
        [&] { t2b = render_run(world.road_network(), traffic, path, frames, &c2b, &cpu2b); });
    a.join();
    b.join();
    const double fps2 = 2.0 * frames / std::max(t2a, t2b);
    std::printf(
        "render 30x32 gray, 3x supersampling, 1 thread : %8.0f frames/s wall, %8.0f per "
        "CPU-second of the thread\n",
        fps1, frames / cpu1);
    std::printf("render, 2 threads with own contexts            : %8.0f frames/s (%.2fx)%s\n", fps2,
                fps2 / fps1, c2a == c1 && c2b == c1 ? "" : "  CHECKSUM MISMATCH");

    // Closed loop: SUMO step with 50 vehicles + ego, traffic read, scene update, render.
    drive::CameraSource cam;
    drive::Frame f;
    const double cl0 = thread_cpu_s();
    const auto t0 = Clock::now();
    for (int i = 0; i < steps; ++i) {
      s += 1.3;
      const drive::EgoPose pose = pose_at(s);
      world.set_ego(pose);
      world.step();
      cam.render(world, pose, f);
    }
    const double tl = seconds_since(t0);
    std::printf(
        "closed loop (step + %zu vehicles + render)      : %8.0f steps/s wall, %8.0f per "
        "CPU-second\n",
        world.vehicles().size(), steps / tl, steps / (thread_cpu_s() - cl0));
    const double cs0 = thread_cpu_s();
    const auto t3 = Clock::now();
    for (int i = 0; i < steps; ++i) {
      s += 1.3;
      world.set_ego(pose_at(s));
      world.step();
    }
    std::printf(
        "  SUMO alone (step + read)                      : %8.0f steps/s wall, %8.0f per "
        "CPU-second\n",
        steps / seconds_since(t3), steps / (thread_cpu_s() - cs0));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "alvinn_render_bench: %s\n", e.what());
    std::filesystem::remove_all(dir);
    return 1;
  }
  std::filesystem::remove_all(dir);
  return 0;
}
