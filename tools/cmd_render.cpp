// `alvinn render`: runs a scenario with the expert driving until --time, then writes the ego
// camera's view (PREFIX_ego.png, enlarged with nearest-neighbour) and a bird's-eye view of
// the same moment (PREFIX_bev.png), for people to look at.

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/output_files.h"
#include "common/problems.h"
#include "drive/camera/camera_source.h"
#include "drive/episodes/episode_factory.h"
#include "drive/world/scenario.h"
#include "drive/world/world.h"
#include "render/camera_renderer.h"
#include "render/image_io.h"
#include "tools/cli_options.h"
#include "tools/commands.h"
#include "tools/scratch_dir.h"

namespace fs = std::filesystem;

namespace alvinn::tools {
namespace {

struct RenderArgs {
  std::string scenario = drive::default_scenario_name();
  NetworkChoice network;
  double time_s = 20;
  std::string out;
  int scale = 10;
  std::string colour = "gray";
  int bev_px = 480;
  double bev_m = 120;
  int traffic = -1;
  std::uint64_t seed = 1;
  long appearance_seed = -1;
  RouteArgs route;
};

// What the last step of the run looked like.
struct Snapshot {
  bool valid = false;
  drive::Frame frame;
  drive::EgoPose ego;
  std::vector<drive::VehicleState> traffic;
  double time_s = 0;
};

void run_render(const RenderArgs& args) {
  Problems problems;
  problems.need(args.time_s > 0, "--time must be positive");
  problems.need(!args.out.empty(), "--out PREFIX is required");
  problems.need(args.bev_px >= 16 && args.bev_px <= 4096, "--bev-px must be in [16, 4096]");
  problems.need(args.bev_m > 1, "--bev-m must exceed 1");
  problems.throw_if_any("alvinn render");
  // Both pictures before any driving: a writable folder, and PNGs replace only PNGs.
  const std::string ego_png = args.out + "_ego.png", bev_png = args.out + "_bev.png";
  for (const auto& png : {ego_png, bev_png}) claim_output_file(png, kPngFileKind);

  ScratchDir work("render");
  drive::Scenario scenario =
      prepare_chosen_scenario(args.scenario, args.network, args.traffic, args.seed, work.path());
  apply_route_options(args.route, scenario);

  Snapshot last;
  drive::EpisodeSpec spec;
  spec.scenario = &scenario;
  spec.seed = args.seed;
  spec.camera = render::CameraConfig{};
  spec.camera->colour = render::parse_colour_mode(args.colour, "--colour");
  render::AppearanceRandomisation randomise;
  randomise.enabled = args.appearance_seed >= 0;
  spec.appearance = render::sample_appearance(
      randomise, static_cast<std::uint64_t>(std::max(0L, args.appearance_seed)));
  spec.length_s = args.time_s;
  spec.length_m = 0;  // no distance limit: stop at --time
  spec.traffic = args.traffic;
  spec.observer = [&](const drive::StepRecord& r) {
    last.valid = r.frame && !r.frame->empty() && r.world;
    if (!last.valid) return;
    last.frame = *r.frame;
    last.ego = r.ego;
    last.traffic = r.world->vehicles();
    last.time_s = r.time_s;
  };
  drive::EpisodeSetup setup(std::move(spec));
  const drive::EpisodeResult result = setup.run();
  drive::CameraSource& cam = *setup.camera();
  if (!last.valid) throw Error(args.scenario, "the episode produced no camera frame");

  render::write_png(ego_png, last.frame.rows, last.frame.cols, last.frame.channels,
                    last.frame.pixels, args.scale);

  // Bird's-eye view of the same scene, centred a little ahead of the ego, with the ego
  // drawn as a white car (its centre is 1.35 m ahead of the rear axle).
  render::BirdsEyeRenderer bev(args.bev_px, args.bev_px);
  bev.set_scene(cam.scene());
  std::vector<render::VehicleInstance> cars;
  drive::SceneBuilder().vehicles(last.traffic, cars);
  render::VehicleInstance ego;
  ego.x = last.ego.x + 1.35 * std::cos(last.ego.heading_rad);
  ego.y = last.ego.y + 1.35 * std::sin(last.ego.heading_rad);
  ego.heading_rad = last.ego.heading_rad;
  ego.length_m = 4.5;
  ego.width_m = 1.8;
  ego.colour = {1.0f, 1.0f, 1.0f};
  cars.push_back(ego);
  const render::Point2 centre{ego.x + 0.25 * args.bev_m * std::cos(ego.heading_rad),
                              ego.y + 0.25 * args.bev_m * std::sin(ego.heading_rad)};
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(args.bev_px) * args.bev_px * 3);
  bev.render(centre, args.bev_m, cars, rgb);
  render::write_png(bev_png, args.bev_px, args.bev_px, 3, rgb, 1);

  std::printf("%s at t = %.1f s (%s, %zu vehicles, ego at %.1f, %.1f): wrote %s and %s\n",
              scenario.name.c_str(), last.time_s, result.end_reason.c_str(), last.traffic.size(),
              last.ego.x, last.ego.y, ego_png.c_str(), bev_png.c_str());
}

}  // namespace

void register_render(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand(
      "render",
      "Drive a scenario with the expert until --time, then write the ego camera view "
      "(PREFIX_ego.png) and a bird's-eye view (PREFIX_bev.png)");
  add_scenario_option(cmd, args->scenario);
  add_network_options(cmd, args->network);
  add_route_options(cmd, args->route);
  cmd->add_option("--time", args->time_s, "[s] simulated time to drive before the picture")
      ->capture_default_str();
  add_out_option(cmd, args->out, "output prefix, e.g. docs/img/oval", true);
  add_scale_option(cmd, args->scale, 100);
  cmd->add_option("--colour", args->colour, "ego camera pixels: gray, rgb or blue")
      ->capture_default_str();
  cmd->add_option("--bev-px", args->bev_px, "bird's-eye image size [px]")->capture_default_str();
  cmd->add_option("--bev-m", args->bev_m, "[m] bird's-eye view width")->capture_default_str();
  add_traffic_option(cmd, args->traffic);
  add_seed_option(cmd, args->seed, "SUMO and traffic seed");
  cmd->add_option("--appearance-seed", args->appearance_seed,
                  "randomise the appearance (light, tones, wear, camera jitter) with this seed");
  cmd->callback([args] { run_render(*args); });
}

}  // namespace alvinn::tools
