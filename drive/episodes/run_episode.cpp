#include "drive/episodes/run_episode.h"

#include <cmath>
#include <limits>
#include <random>

#include "common/error.h"
#include "drive/world/route_planner.h"
#include "drive/world/world.h"

namespace alvinn::drive {
namespace {

constexpr double kLeaderRangeM = 120.0;   // [m] how far ahead the speed controller looks
constexpr double kProjectWindowM = 60.0;  // [m] search window for per-step projections

// The ego route: the scenario's (checked, looped if asked), a drive-on from a start edge, or
// an automatic one; long enough for the episode.
std::vector<std::string> pick_route(const World& world, const Scenario& s, double want_m) {
  const RoadGraph& g = world.graph();
  std::vector<std::string> route;
  if (!s.ego_route.empty()) {
    const auto problems = check_route(g, s.ego_route, s.ego_loop);
    if (!problems.empty()) {
      std::string msg;
      for (const auto& p : problems) msg += (msg.empty() ? "" : "; ") + p;
      throw Error(s.source_file, msg);
    }
    route = repeat_route(g, s.ego_route, s.ego_loop, want_m);
  } else if (!s.ego_start_edge.empty()) {
    if (!g.has_edge(s.ego_start_edge)) {
      throw Error(s.source_file,
                  "ego start edge '" + s.ego_start_edge + "' does not exist in the network");
    }
    route = drive_on_from(g, s.ego_start_edge, want_m);
  } else {
    route = auto_route(g, want_m);
    if (route.empty()) throw Error(s.source_file, "the network has no drivable edge for the ego");
  }
  return route;
}

// Distance to the nearest vehicle ahead in the ego's lane (bumper to bumper) and its speed.
void find_leader(const Path& path, const PathProjection& ego_centre, const VehicleParams& vp,
                 const std::vector<VehicleState>& traffic, double& gap_m, double& speed_mps) {
  gap_m = std::numeric_limits<double>::infinity();
  speed_mps = 0;
  const Vec2 c = ego_centre.point;
  for (const VehicleState& v : traffic) {
    const double dx = v.x - c.x, dy = v.y - c.y;
    if (dx * dx + dy * dy > kLeaderRangeM * kLeaderRangeM) continue;
    const PathProjection p = path.project_near({v.x, v.y}, ego_centre, kLeaderRangeM);
    const double ds = p.s_m - ego_centre.s_m;
    if (ds <= 0 || ds > kLeaderRangeM) continue;
    // In our lane when its body overlaps the lane by more than 0.2 m.
    const double half = 0.5 * path.width_at(p.s_m) + 0.5 * v.width_m - 0.2;
    if (std::abs(p.lateral_m) > half) continue;
    const double gap = ds - 0.5 * vp.length_m - 0.5 * v.length_m;
    if (gap < gap_m) {
      gap_m = gap;
      speed_mps = v.speed_mps;
    }
  }
}

EgoPose pose_on_path(const Path& path, double s_rear, double speed) {
  const Vec2 p = path.point_at(s_rear);
  return {p.x, p.y, path.heading_at(s_rear), speed};
}

}  // namespace

EpisodeResult run_episode(const Scenario& scenario, Policy& policy, const EpisodeOptions& opt) {
  const VehicleParams& vp = opt.vehicle;
  const double length_m = opt.length_m >= 0 ? opt.length_m : scenario.length_m;
  const double length_s = opt.length_s >= 0 ? opt.length_s : scenario.length_s;
  // Slow progress (a jam) must still end: at most this long [s].
  const double time_limit_s = length_s > 0 ? length_s : length_m / 2.0 + 120.0;

  WorldOptions wo;
  wo.seed = opt.seed;
  wo.ego_length_m = vp.length_m;
  wo.ego_width_m = vp.width_m;
  wo.ego_front_offset_m = vp.front_offset_m();
  World world(scenario, wo);

  const double want_m = (length_m > 0 ? length_m : scenario.target_speed_mps * length_s) + 300.0;
  const std::vector<std::string> route = pick_route(world, scenario, want_m);
  const Path path = route_path(world.graph(), route, scenario.ego_lane);
  world.add_ego(route, scenario.ego_lane);
  world.set_traffic(opt.traffic_vehicles >= 0 ? opt.traffic_vehicles : scenario.traffic_vehicles);
  world.step();  // inserts the ego at the start of its route, and the traffic

  EpisodeResult res;
  res.policy = policy.name();
  res.route_length_m = path.length_m();
  policy.reset(opt.seed);
  Expert expert(opt.expert);
  Monitor monitor({scenario.max_offset_m, scenario.collision_intervention});
  EpisodeMetrics& m = res.metrics;
  std::mt19937_64 noise_rng(opt.seed ^ 0xA5A5A5A5ull);
  std::normal_distribution<double> gauss(0.0, 1.0);
  double noise = 0;

  const double dt = world.step_s();
  VehicleState2D car;
  car.pose = pose_on_path(path, vp.rear_overhang_m + 0.1, 0.5 * scenario.target_speed_mps);
  PathProjection rear_proj = path.project({car.pose.x, car.pose.y});
  Observation obs;
  if (opt.keep_trajectory) res.trajectory.reserve(static_cast<std::size_t>(time_limit_s / dt) + 1);
  const double t0 = world.time_s();

  for (std::int64_t step = 0;; ++step) {
    const double t = world.time_s() - t0;
    if (length_m > 0 && m.distance_m >= length_m) {
      res.end_reason = "distance";
      break;
    }
    if (length_s > 0 && t >= length_s) {
      res.end_reason = "time";
      break;
    }
    if (t >= time_limit_s) {
      res.end_reason = "time_limit";
      break;
    }
    rear_proj = path.project_near({car.pose.x, car.pose.y}, rear_proj, kProjectWindowM);
    if (rear_proj.s_m >= path.length_m() - 2.0 * lookahead_m(opt.expert, car.pose.speed_mps)) {
      res.end_reason = "route_end";
      break;
    }

    // Sense.
    obs.time_s = t;
    obs.speed_mps = car.pose.speed_mps;
    if (opt.camera) opt.camera->render(world, car.pose, obs.frame);
    PolicyContext ctx{&world, &car.pose, &path, &rear_proj, dt, static_cast<std::uint64_t>(step)};
    const double label = expert.act(obs, ctx).curvature_per_m;
    const Action act = policy.act(obs, ctx);
    const EgoPose seen = car.pose;

    // Steering noise (diagnostic): an Ornstein-Uhlenbeck process added to the command.
    double cmd = act.curvature_per_m;
    if (opt.noise_std_per_m > 0) {
      const double a = dt / opt.noise_tau_s;
      noise += -a * noise + opt.noise_std_per_m * std::sqrt(2.0 * a) * gauss(noise_rng);
      cmd += noise;
    }

    // Speed: the lower of the target and the curve limit ahead, then IDM to the leader.
    const Vec2 centre = vehicle_centre(vp, car.pose);
    PathProjection centre_proj = path.project_near(centre, rear_proj, kProjectWindowM);
    const double v = car.pose.speed_mps;
    const double brake_dist = v * v / (2.0 * vp.comfort_decel_mps2) + 15.0;
    const double kappa = path.max_curvature(centre_proj.s_m, centre_proj.s_m + brake_dist);
    double v_target = scenario.target_speed_mps;
    if (kappa > 1e-6) v_target = std::min(v_target, std::sqrt(vp.max_lateral_accel_mps2 / kappa));
    double gap = 0, leader_v = 0;
    find_leader(path, centre_proj, vp, world.vehicles(), gap, leader_v);
    const double accel = idm_accel(vp, v, v_target, gap, leader_v);
    m.min_leader_gap_m = std::min(m.min_leader_gap_m, gap);
    m.sum_traffic_vehicles += static_cast<double>(world.vehicles().size());
    const double seen_offset_m = centre_proj.lateral_m;
    const double seen_heading_error_rad = wrap_angle(seen.heading_rad - centre_proj.heading_rad);

    // Act.
    step_bicycle(vp, cmd, accel, dt, car);
    m.distance_m += 0.5 * (v + car.pose.speed_mps) * dt;
    m.elapsed_s += dt;
    ++m.steps;
    if (act.who == Driver::kExpert) ++m.expert_steps;
    world.set_ego(car.pose);
    world.step();

    // Judge the new pose against the traffic of the same instant.
    const Vec2 c1 = vehicle_centre(vp, car.pose);
    centre_proj = path.project_near(c1, centre_proj, kProjectWindowM);
    const Box ego_box{c1, car.pose.heading_rad, vp.length_m, vp.width_m};
    const Assessment as = monitor.assess(ego_box, centre_proj, 0.5 * path.width_at(centre_proj.s_m),
                                         world.vehicles(), m);

    if (opt.keep_trajectory) {
      res.trajectory.push_back({t, seen.x, seen.y, seen.heading_rad, seen.speed_mps,
                                car.curvature_per_m, label, seen_offset_m, act.who,
                                as.intervention});
    }
    if (opt.observer) {
      StepRecord r;
      r.step = step;
      r.time_s = t;
      r.frame = &obs.frame;
      r.expert_curvature_per_m = label;
      r.driver_curvature_per_m = act.curvature_per_m;
      r.applied_curvature_per_m = car.curvature_per_m;
      r.activations = &act.activations;
      r.who = act.who;
      r.ego = seen;
      r.lateral_offset_m = seen_offset_m;
      r.heading_error_rad = seen_heading_error_rad;
      r.intervention = as.intervention;
      r.collision = as.collision;
      r.world = &world;
      r.route = &path;
      opt.observer(r);
    }

    if (as.intervention) {
      // The safety driver puts the car back on the lane centre, heading along the lane.
      // The centre goes exactly onto the centre line, the heading along the lane there.
      const Vec2 c = path.point_at(centre_proj.s_m);
      const double h = path.heading_at(centre_proj.s_m);
      car.pose = {c.x - vp.centre_offset_m() * std::cos(h),
                  c.y - vp.centre_offset_m() * std::sin(h), h, car.pose.speed_mps};
      car.curvature_per_m = 0;
      noise = 0;
      rear_proj = path.project_near({car.pose.x, car.pose.y}, centre_proj, kProjectWindowM);
    }
  }
  return res;
}

}  // namespace alvinn::drive
