// Render throughput of the ego camera (30x32, 3x supersampling, gray) on the built-in oval
// scenario with 50 vehicles of traffic: frames/s on one thread, on two threads with their
// own OSMesa contexts, and the closed loop (SUMO step + scene update + render + readout).
// Usage: alvinn_render_bench [frames_per_thread=4000] [closed_loop_steps=3000] [repetitions=3]
// LP_NUM_THREADS defaults to 0 (set by the render context); results go to stdout.

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <barrier>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "drive/camera/camera_source.h"
#include "drive/world/path.h"
#include "drive/world/route_planner.h"
#include "drive/world/network_build.h"
#include "drive/world/scenario.h"
#include "drive/world/world.h"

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
// `ready` runs after the context and scene are set up, right before the timed loop (a start
// barrier, so that concurrent runs overlap for their whole timed part).
double render_run(const drive::RoadNetwork& net, const std::vector<drive::VehicleState>& traffic,
                  const drive::Path& path, int frames, std::uint64_t* checksum, double* cpu_s,
                  const std::function<void()>& ready = {}) {
  drive::CameraSource cam;
  drive::Frame f;
  cam.render(net, traffic, {path.point_at(0).x, path.point_at(0).y, path.heading_at(0), 0}, f);
  if (ready) ready();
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
  const int repetitions = argc > 3 ? std::max(1, std::atoi(argv[3])) : 3;
  setenv("SUMO_HOME", "/usr/share/sumo", 0);
  const auto dir =
      std::filesystem::temp_directory_path() / ("alvinn_render_bench_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  try {
    const drive::Scenario sc =
        drive::convert_network(drive::materialize_builtin("oval", dir.string()), dir.string());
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
    const drive::RoadNetwork& net = world.road_network();
    std::printf("scenario oval: %zu lanes, %zu traffic vehicles, route %.0f m\n",
                world.road_network().lanes.size(), traffic.size(), path.length_m());

    // Repetitions interleave the three set-ups; best-of each, since other load on a shared
    // machine only ever slows a run down.
    std::uint64_t c1 = 0;
    double best1 = 0, best2 = 0, bestp = 0, cpu1_best = 0;
    double cpu_ratio[2] = {0, 0}, per_cpu[2] = {0, 0};
    bool ok = true;
    for (int r = 0; r < repetitions; ++r) {
      double cpu1 = 0;
      const double fps1 = frames / render_run(net, traffic, path, frames, &c1, &cpu1);
      if (fps1 > best1) best1 = fps1, cpu1_best = frames / cpu1;

      // Two threads, each with its own context, started together.
      std::uint64_t c2[2] = {0, 0};
      double t2[2] = {0, 0}, cpu2[2] = {0, 0};
      std::barrier start(2);
      std::vector<std::thread> threads;
      for (int k = 0; k < 2; ++k)
        threads.emplace_back([&, k] {
          t2[k] = render_run(net, traffic, path, frames, &c2[k], &cpu2[k],
                             [&] { start.arrive_and_wait(); });
        });
      for (auto& t : threads) t.join();
      ok = ok && c2[0] == c1 && c2[1] == c1;
      const double fps2 = 2.0 * frames / std::max(t2[0], t2[1]);
      if (fps2 > best2) {
        best2 = fps2;
        for (int k = 0; k < 2; ++k) per_cpu[k] = frames / cpu2[k], cpu_ratio[k] = cpu2[k] / t2[k];
      }

      // Two processes, each with its own context (what `--workers 2` does), started together
      // once both are set up; each reports its timed seconds through a pipe.
      int up[2], go[2];
      if (pipe(up) != 0 || pipe(go) != 0) throw std::runtime_error("pipe failed");
      pid_t kids[2];
      for (pid_t& kid : kids) {
        kid = fork();
        if (kid == 0) {
          std::uint64_t c = 0;
          double cpu = 0;
          const double t = render_run(net, traffic, path, frames, &c, &cpu, [&] {
            char byte = 0;
            if (write(up[1], &byte, 1) != 1 || read(go[0], &byte, 1) != 1) _exit(4);
          });
          const bool written = write(up[1], &t, sizeof t) == static_cast<ssize_t>(sizeof t);
          _exit(written && c == c1 ? 0 : 3);
        }
      }
      char bytes[2] = {0, 0};
      ok = ok && read(up[0], bytes, 1) == 1 && read(up[0], bytes + 1, 1) == 1;
      ok = ok && write(go[1], bytes, 2) == 2;
      double tp = 0;
      for (int k = 0; k < 2; ++k) {
        double t = 0;
        ok = ok && read(up[0], &t, sizeof t) == static_cast<ssize_t>(sizeof t);
        tp = std::max(tp, t);
      }
      for (pid_t kid : kids) {
        int status = 0;
        waitpid(kid, &status, 0);
        ok = ok && WIFEXITED(status) && WEXITSTATUS(status) == 0;
      }
      for (int fd : {up[0], up[1], go[0], go[1]}) close(fd);
      if (tp > 0) bestp = std::max(bestp, 2.0 * frames / tp);
    }
    std::printf(
        "render 30x32 gray, 3x supersampling, 1 thread : %8.0f frames/s wall, %8.0f per "
        "CPU-second of the thread\n",
        best1, cpu1_best);
    std::printf("render, 2 threads with own contexts            : %8.0f frames/s (%.2fx)\n",
                best2, best2 / best1);
    // Per CPU-second of each thread: lower than the one-thread figure means the threads slow
    // each other down through the hardware (shared cache, memory); CPU time under wall time
    // means they wait: llvmpipe rasterises every scene of a process through one rasteriser
    // behind one mutex (lp_setup.c, screen->rast_mutex) and OSMesa makes one screen per
    // process, so threads share it and processes do not.
    std::printf("  per thread: %.0f and %.0f frames per CPU-second; CPU/wall %.2f and %.2f\n",
                per_cpu[0], per_cpu[1], cpu_ratio[0], cpu_ratio[1]);
    std::printf("render, 2 processes with own contexts          : %8.0f frames/s (%.2fx)\n",
                bestp, bestp / best1);
    std::printf("best of %d repetitions%s\n", repetitions,
                ok ? "" : "; CHECKSUM MISMATCH OR A CHILD FAILED");
    if (!ok) throw std::runtime_error("renders differ between threads/processes");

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
