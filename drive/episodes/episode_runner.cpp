#include "drive/episodes/episode_runner.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <cstdio>

#include "common/error.h"
#include "common/problems.h"
#include "datasets/episode.h"
#include "drive/drivers/lane_change_gap.h"
#include "drive/world/route_planner.h"
#include "drive/world/signals.h"
#include "drive/world/world.h"

namespace alvinn::drive {
namespace {

constexpr double kLeaderRangeM = 120.0;   // [m] how far ahead the speed controller looks
constexpr double kProjectWindowM = 60.0;  // [m] search window for per-step projections
constexpr double kMovedM = 0.5;           // [m] moving less than this is standing still
constexpr double kYieldHorizonS = 3.0;    // [s] a priority foe due this soon must go first
constexpr double kFoeRangeM = 150.0;      // [m] foes farther from the junction are ignored
constexpr double kMissedTurnTailM = 10.0;  // [m] after the junction, still part of the turn
constexpr std::size_t kMaxInfractionLines = 200;  // per episode, in EpisodeResult::infractions

// Distance to the nearest vehicle ahead in the ego's lane (bumper to bumper) and its speed.
void find_leader(const Path& path, const PathProjection& ego_centre, const VehicleParams& vp,
                 const std::vector<VehicleState>& traffic, double& gap_m, double& speed_mps,
                 std::string& id) {
  gap_m = std::numeric_limits<double>::infinity();
  speed_mps = 0;
  id.clear();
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
      id = v.id;
    }
  }
}

// The planner's view of SUMO's junctions: each link's state read through World this step.
class SumoJunctions final : public JunctionOracle {
 public:
  explicit SumoJunctions(const World& world) : world_(world) {}
  LinkStatus status(const RouteCrossing& c, bool with_foes) override {
    return link_status(world_, c.from_lane, c.to_lane, with_foes, kFoeRangeM, c.turn_rad);
  }

 private:
  const World& world_;
};

// "collision with a vehicle" and which: its id, speed, heading and where it touched the ego
// (ahead, behind, left, right in the ego's frame), for the infraction line.
std::string collision_text(const Box& ego, double ego_speed_mps,
                           const std::vector<VehicleState>& traffic) {
  std::string out = "collision with a vehicle";
  for (const VehicleState& v : traffic) {
    if (!boxes_overlap(ego, Box{{v.x, v.y}, v.heading_rad, v.length_m, v.width_m})) continue;
    const double dx = v.x - ego.centre.x, dy = v.y - ego.centre.y;
    const double c = std::cos(ego.heading_rad), s = std::sin(ego.heading_rad);
    const double ahead = c * dx + s * dy, left = -s * dx + c * dy;
    const char* where = std::abs(ahead) >= std::abs(left) ? (ahead > 0 ? "ahead" : "behind")
                                                          : (left > 0 ? "left" : "right");
    char text[200];
    std::snprintf(text, sizeof text,
                  " ('%s' %s at %.1f m/s, heading %+.0f deg to the ego's; the ego at %.1f m/s)",
                  v.id.c_str(), where, v.speed_mps,
                  wrap_angle(v.heading_rad - ego.heading_rad) * 180 / M_PI, ego_speed_mps);
    out += text;
    break;
  }
  return out;
}

EgoPose pose_on_path(const Path& path, double s_rear, double speed) {
  const Vec2 p = path.point_at(s_rear);
  return {p.x, p.y, path.heading_at(s_rear), speed};
}

}  // namespace

EpisodeRunner::EpisodeRunner(const Scenario& scenario, const EpisodeOptions& options)
    : scenario_(scenario),
      options_(options),
      expert_(options.expert),
      planner_(scenario.planner),
      monitor_({scenario.max_offset_m, scenario.collision_intervention}) {}

EpisodeRunner::~EpisodeRunner() = default;

const World& EpisodeRunner::world() const {
  ALVINN_CHECK(world_ != nullptr);
  return *world_;
}

void EpisodeRunner::begin() {
  ALVINN_CHECK(phase_ == Phase::kNew);
  const VehicleParams& vp = options_.vehicle;
  length_m_ = options_.length_m >= 0 ? options_.length_m : scenario_.length_m;
  length_s_ = options_.length_s >= 0 ? options_.length_s : scenario_.length_s;
  // Slow progress (a jam) must still end: at most this long [s].
  time_limit_s_ = length_s_ > 0 ? length_s_ : length_m_ / 2.0 + 120.0;

  WorldOptions wo;
  wo.seed = options_.seed;
  wo.ego_length_m = vp.length_m;
  wo.ego_width_m = vp.width_m;
  wo.ego_front_offset_m = vp.front_offset_m();
  world_ = std::make_unique<World>(scenario_, wo);

  const double want_m =
      (length_m_ > 0 ? length_m_ : scenario_.target_speed_mps * length_s_) + 300.0;
  // The route: the scenario's, or planned (seeded: episodes differ in the turns they take).
  const std::vector<std::string> route =
      plan_ego_route(world_->graph(), scenario_, want_m, options_.seed);
  // The ego departs on its lane of the first edge: a lane the road does not have is the
  // scenario's mistake (further on, the path keeps to the nearest lane there is).
  const int lanes = static_cast<int>(world_->graph().lanes(route.front()).size());
  if (scenario_.ego_lane >= lanes) {
    throw Error(scenario_.source_file.empty() ? scenario_.name : scenario_.source_file,
                "the ego is to drive lane " + std::to_string(scenario_.ego_lane) +
                    " (ego.lane, or NAME:lane=N), but the route's first edge '" + route.front() +
                    "' has " + std::to_string(lanes) + (lanes == 1 ? " lane" : " lanes") +
                    " (0 = the rightmost)");
  }
  RoutePath planned = route_path_with_lanes(world_->graph(), route, scenario_.ego_lane);
  commands_ = RouteCommands(world_->graph(), planned);
  path_ = std::move(planned.path);
  route_lanes_ = RouteLanes(planned);
  curvature_ = CurvatureProfile(path_);
  junctions_ = std::make_unique<SumoJunctions>(*world_);
  planner_.reset();
  crossing_missed_.assign(route_lanes_.crossings().size(), 0);
  // A junction turn is a crossing inside a command window (the route has a choice there).
  crossing_turn_.clear();
  for (const RouteCrossing& c : route_lanes_.crossings()) {
    crossing_turn_.push_back(
        commands_.at(0.5 * (c.s_stop_m + c.s_exit_m)) != RouteCommand::kFollowLane ? 1 : 0);
  }
  world_->add_ego(route, scenario_.ego_lane);
  route_edges_ = route;
  expert_.reset(options_.seed);
  world_->set_traffic(options_.traffic_vehicles >= 0 ? options_.traffic_vehicles
                                                     : scenario_.traffic_vehicles);
  world_->step();  // inserts the ego at the start of its route, and the traffic

  result_ = EpisodeResult{};
  result_.route_length_m = path_.length_m();
  dt_s_ = world_->step_s();
  car_ = VehicleState2D{};
  car_.pose = pose_on_path(path_, vp.rear_overhang_m + 0.1, 0.5 * scenario_.target_speed_mps);
  rear_proj_ = path_.project({car_.pose.x, car_.pose.y});
  if (options_.keep_trajectory) {
    result_.trajectory.reserve(static_cast<std::size_t>(time_limit_s_ / dt_s_) + 1);
  }
  t0_s_ = world_->time_s();
  step_ = 0;
  // Junctions whose stop line the car's front is already past are not judged.
  const double front_s = rear_proj_.s_m + vp.front_offset_m();
  next_crossing_ = 0;
  next_crossing_ = route_lanes_.next_crossing(std::nextafter(front_s, HUGE_VAL));
  leg_ = 0;
  off_road_now_ = false;
  first_missed_m_ = first_missed_s_ = -1;
  stuck_s_ = options_.stuck_s >= 0 ? options_.stuck_s : scenario_.stuck_s;
  anchor_ = {car_.pose.x, car_.pose.y};
  anchor_t_s_ = 0;
  leader_id_.clear();
  phase_ = Phase::kBetween;
}

bool EpisodeRunner::done() {
  ALVINN_CHECK(phase_ != Phase::kNew);
  if (phase_ == Phase::kEnded) return true;
  if (phase_ != Phase::kBetween) return false;  // this step has been checked already
  const EpisodeMetrics& m = result_.metrics;
  const double t = world_->time_s() - t0_s_;
  if (length_m_ > 0 && m.distance_m >= length_m_) {
    end_reason_ = "distance";
  } else if (length_s_ > 0 && t >= length_s_) {
    end_reason_ = "time";
  } else if (t >= time_limit_s_) {
    end_reason_ = "time_limit";
    char why[160];
    std::snprintf(why, sizeof why,
                  "the time limit of %.0f s ran out after %.0f of %.0f m (a jam or a slow car)",
                  time_limit_s_, m.distance_m, length_m_);
    result_.end_detail = why;
  } else if (stuck_s_ > 0 && t - anchor_t_s_ >= stuck_s_) {
    end_reason_ = "stuck";
    result_.end_detail = stuck_detail(t);
  } else {
    rear_proj_ = path_.project_near({car_.pose.x, car_.pose.y}, rear_proj_, kProjectWindowM);
    const double margin_m = 2.0 * lookahead_m(options_.expert, car_.pose.speed_mps);
    if (rear_proj_.s_m >= path_.length_m() - margin_m) end_reason_ = "route_end";
  }
  if (!end_reason_.empty()) {
    result_.end_reason = end_reason_;
    finish(t);
    phase_ = Phase::kEnded;
    return true;
  }
  phase_ = Phase::kReady;
  return false;
}

const Sensed& EpisodeRunner::sense() {
  ALVINN_CHECK_MSG(!done(), "sense() after the episode ended");
  ALVINN_CHECK(phase_ == Phase::kReady);
  Sensed& s = sensed_;
  s.step = step_;
  s.ego = car_.pose;
  s.observation.time_s = world_->time_s() - t0_s_;
  s.observation.speed_mps = car_.pose.speed_mps;
  if (options_.camera) options_.camera->render(*world_, car_.pose, s.observation.frame);
  // The command where the car's front is (the navigator speaks as the junction nears).
  s.observation.command = static_cast<std::uint8_t>(
      commands_.at(rear_proj_.s_m + options_.vehicle.front_offset_m()));
  context_ = PolicyContext{world_.get(), &car_.pose, &path_,
                           &rear_proj_,  dt_s_,      static_cast<std::uint64_t>(step_),
                           &curvature_,  &route_edges_, leg_};
  s.expert_curvature_per_m = expert_.act(s.observation, context_).curvature_per_m;
  // The car's centre on the route, for the offset the frame was taken at and for the speed
  // controller.
  const Vec2 centre = vehicle_centre(options_.vehicle, car_.pose);
  centre_proj_ = path_.project_near(centre, rear_proj_, kProjectWindowM);
  s.lateral_offset_m = centre_proj_.lateral_m;
  s.heading_error_rad = wrap_angle(car_.pose.heading_rad - centre_proj_.heading_rad);
  phase_ = Phase::kSensed;
  return s;
}

void EpisodeRunner::act(Action action) {
  ALVINN_CHECK(phase_ == Phase::kSensed);
  action_ = std::move(action);
  phase_ = Phase::kActed;
}

void EpisodeRunner::act(double curvature_per_m) {
  Action a;
  a.curvature_per_m = curvature_per_m;
  a.who = Driver::kLearner;
  act(std::move(a));
}

void EpisodeRunner::advance() {
  ALVINN_CHECK(phase_ == Phase::kActed);
  const VehicleParams& vp = options_.vehicle;
  EpisodeMetrics& m = result_.metrics;
  const double cmd = options_.action_hook
                         ? options_.action_hook->perturb(action_.curvature_per_m, dt_s_)
                         : action_.curvature_per_m;

  // Speed: the planner's limits ahead (curves, lane limits, lights, right of way) and IDM
  // to the leader, whichever asks for less; the same controller whoever steers.
  const double v = car_.pose.speed_mps;
  PlanInput in;
  in.curvature = &curvature_;
  in.lanes = &route_lanes_;
  in.junctions = junctions_.get();
  in.s_centre_m = centre_proj_.s_m;
  in.front_ahead_m = 0.5 * vp.length_m;
  in.speed_mps = v;
  in.target_speed_mps = scenario_.target_speed_mps;
  in.max_decel_mps2 = vp.max_decel_mps2;
  in.max_accel_mps2 = vp.max_accel_mps2;
  in.length_m = vp.length_m;
  in.dt_s = dt_s_;
  double gap = 0, leader_v = 0;
  find_leader(path_, centre_proj_, vp, world_->vehicles(), gap, leader_v, leader_id_);
  leader_gap_m_ = gap;
  leader_speed_mps_ = leader_v;
  in.leader_rear_s_m = centre_proj_.s_m + 0.5 * vp.length_m + gap;
  in.leader_speed_mps = leader_v;
  in.lane_change_gate_s_m =
      lane_change_gate(route_lanes_, &world_->graph(), centre_proj_.s_m,
                       centre_proj_.s_m + 0.5 * vp.length_m, v, vp.length_m, world_->vehicles())
          .gate_s_m;
  plan_ = planner_.plan(in);
  const double accel =
      std::min(idm_accel(vp, v, plan_.cruise_mps, gap, leader_v), plan_.accel_limit_mps2);
  m.min_leader_gap_m = std::min(m.min_leader_gap_m, gap);
  m.sum_traffic_vehicles += static_cast<double>(world_->vehicles().size());

  speed_before_mps_ = v;
  step_bicycle(vp, cmd, accel, dt_s_, car_);
  m.distance_m += 0.5 * (v + car_.pose.speed_mps) * dt_s_;
  m.elapsed_s += dt_s_;
  ++m.steps;
  if (action_.who == Driver::kExpert) ++m.expert_steps;
  world_->set_ego(car_.pose);
  world_->step();
  phase_ = Phase::kAdvanced;
}

const Assessment& EpisodeRunner::judge() {
  ALVINN_CHECK(phase_ == Phase::kAdvanced);
  const VehicleParams& vp = options_.vehicle;
  // The new pose against the traffic of the same instant.
  const Vec2 c1 = vehicle_centre(vp, car_.pose);
  centre_proj_ = path_.project_near(c1, centre_proj_, kProjectWindowM);
  const Box ego_box{c1, car_.pose.heading_rad, vp.length_m, vp.width_m};
  assessment_ = monitor_.assess(ego_box, centre_proj_, 0.5 * path_.width_at(centre_proj_.s_m),
                                world_->vehicles(), result_.metrics);
  const double t_now = world_->time_s() - t0_s_;
  step_infractions_ = assessment_.collision ? datasets::kInfractionCollision : 0;
  judge_junctions(t_now);
  judge_off_road(t_now, 0.5 * (speed_before_mps_ + car_.pose.speed_mps) * dt_s_);
  if (assessment_.collision) {
    note_infraction(t_now, collision_text(ego_box, car_.pose.speed_mps, world_->vehicles()));
  }
  // Moving: the stuck clock starts again.
  if (std::hypot(car_.pose.x - anchor_.x, car_.pose.y - anchor_.y) > kMovedM) {
    anchor_ = {car_.pose.x, car_.pose.y};
    anchor_t_s_ = t_now;
  }

  const Sensed& s = sensed_;
  if (options_.keep_trajectory) {
    result_.trajectory.push_back({s.observation.time_s, s.ego.x, s.ego.y, s.ego.heading_rad,
                                  s.ego.speed_mps, car_.curvature_per_m, s.expert_curvature_per_m,
                                  s.lateral_offset_m, action_.who, assessment_.intervention});
  }
  if (options_.observer) {
    StepRecord r;
    r.step = s.step;
    r.time_s = s.observation.time_s;
    r.frame = &s.observation.frame;
    r.expert_curvature_per_m = s.expert_curvature_per_m;
    r.driver_curvature_per_m = action_.curvature_per_m;
    r.applied_curvature_per_m = car_.curvature_per_m;
    r.activations = &action_.activations;
    r.who = action_.who;
    r.ego = s.ego;
    r.lateral_offset_m = s.lateral_offset_m;
    r.heading_error_rad = s.heading_error_rad;
    r.intervention = assessment_.intervention;
    r.collision = assessment_.collision;
    r.infractions = step_infractions_;
    r.command = s.observation.command;
    r.world = world_.get();
    r.route = &path_;
    options_.observer(r);
  }

  if (assessment_.intervention) {
    // Where on the planned path it happened (the car's centre, before the reset).
    switch (commands_.place_at(centre_proj_.s_m, curvature_.at(centre_proj_.s_m))) {
      case RoutePlace::kTurn:
        ++result_.metrics.interventions_turn;
        break;
      case RoutePlace::kJunctionStraight:
        ++result_.metrics.interventions_junction_straight;
        break;
      case RoutePlace::kLaneChange:
        ++result_.metrics.interventions_lane_change;
        break;
      case RoutePlace::kCurve:
        ++result_.metrics.interventions_curve;
        break;
      case RoutePlace::kStraightRoad:
        ++result_.metrics.interventions_straight_road;
        break;
    }
    // The safety driver puts the car back on the lane centre, heading along the lane: the
    // centre goes exactly onto the centre line.
    const Vec2 c = path_.point_at(centre_proj_.s_m);
    const double h = path_.heading_at(centre_proj_.s_m);
    car_.pose = {c.x - vp.centre_offset_m() * std::cos(h), c.y - vp.centre_offset_m() * std::sin(h),
                 h, car_.pose.speed_mps};
    car_.curvature_per_m = 0;
    if (options_.action_hook) options_.action_hook->on_reset();
    rear_proj_ = path_.project_near({car_.pose.x, car_.pose.y}, centre_proj_, kProjectWindowM);
  }
  ++step_;
  phase_ = Phase::kBetween;
  return assessment_;
}

void EpisodeRunner::note_infraction(double t_s, const std::string& what) {
  if (result_.infractions.size() >= kMaxInfractionLines) return;
  char head[64];
  std::snprintf(head, sizeof head, "t %.1f s, s %.0f m: ", t_s, centre_proj_.s_m);
  result_.infractions.push_back(head + what);
}

void EpisodeRunner::judge_junctions(double t_s) {
  EpisodeMetrics& m = result_.metrics;
  const VehicleParams& vp = options_.vehicle;
  // The front bumper crossing a stop line: what did the junction say at that instant?
  const double front_s = centre_proj_.s_m + 0.5 * vp.length_m;
  const auto& crossings = route_lanes_.crossings();
  while (next_crossing_ < crossings.size() && crossings[next_crossing_].s_stop_m <= front_s) {
    if (crossing_turn_[next_crossing_]) {
      ++m.junction_turns;
      crossing_turn_[next_crossing_] = 2;  // counted: a miss there is a missed junction turn
    }
    const RouteCrossing& c = crossings[next_crossing_++];
    if (c.to_lane.empty()) continue;
    const LinkStatus link = link_status(*world_, c.from_lane, c.to_lane, true, kFoeRangeM);
    if (link.state == '?') continue;
    const std::string where = "'" + c.from_lane + "' -> '" + c.to_lane + "'";
    // A priority foe inside the junction, or due within kYieldHorizonS.
    const bool foe = link.foe_in_junction || link.foe_arrival_s <= kYieldHorizonS;
    const double foe_eta_s = link.foe_in_junction ? 0.0 : link.foe_arrival_s;
    if (is_red(link.state)) {
      ++m.red_lights;
      step_infractions_ |= datasets::kInfractionRedLight;
      note_infraction(t_s, "red light (" + std::string(1, link.state) + ") at " + where);
    } else if (must_yield(link.state) && foe) {
      ++m.yield_failures;
      step_infractions_ |= datasets::kInfractionYield;
      char eta[48];
      std::snprintf(eta, sizeof eta, "%.1f s", foe_eta_s);
      note_infraction(t_s, "failure to yield to '" + link.foe_id + "' (" +
                               (foe_eta_s > 0 ? "due in " + std::string(eta) : "in the junction") +
                               ") at " + where);
    }
  }
  // An intervention in a junction (or just after it) means the car did not take the route
  // through it: a missed turn, once per junction.
  if (!assessment_.intervention) return;
  const double s = centre_proj_.s_m;
  const std::size_t from = next_crossing_ >= 2 ? next_crossing_ - 2 : 0;
  for (std::size_t k = from; k < crossings.size() && k <= next_crossing_; ++k) {
    const RouteCrossing& c = crossings[k];
    if (crossing_missed_[k] || s < c.s_stop_m || s > c.s_exit_m + kMissedTurnTailM) continue;
    crossing_missed_[k] = 1;
    ++m.missed_turns;
    if (crossing_turn_[k] == 2) ++m.missed_junction_turns;
    step_infractions_ |= datasets::kInfractionMissedTurn;
    if (first_missed_m_ < 0) {
      first_missed_m_ = m.distance_m;
      first_missed_s_ = t_s;
    }
    char what[160];
    std::snprintf(what, sizeof what, "missed turn (left the route %.1f m off, turn %+.0f deg) after '",
                  assessment_.lateral_offset_m, c.turn_rad * 180.0 / M_PI);
    note_infraction(t_s, what + c.from_lane + "'");
  }
}

void EpisodeRunner::judge_off_road(double t_s, double step_m) {
  EpisodeMetrics& m = result_.metrics;
  const double s = centre_proj_.s_m;
  const auto& spans = route_lanes_.spans();
  while (leg_ + 1 < spans.size() && spans[leg_].s_end_m < s) ++leg_;
  bool off = false;
  if (leg_ < spans.size()) {
    const RouteEdgeSpan& l = spans[leg_];
    // Inside a junction (between edges) the whole junction surface is road.
    if (s >= l.s_begin_m && s <= l.s_end_m) {
      const bool left = assessment_.lateral_offset_m > 0;
      // Lanes beside the path on that side: of the lane it enters the edge on and the one it
      // leaves by (they differ when it changes lanes), the fewer.
      const int lane_count = static_cast<int>(world_->graph().lanes(l.edge_id).size());
      auto beside = [&](const LaneGeometry* lane) {
        return left ? lane_count - 1 - lane->index : lane->index;
      };
      const int lanes_beside = std::min(beside(l.entry_lane), beside(l.exit_lane));
      off = lanes_beside == 0 && assessment_.body_reach_m > 0.5 * path_.width_at(s);
      if (off && !off_road_now_) {
        ++m.off_road;
        step_infractions_ |= datasets::kInfractionOffRoad;
        note_infraction(t_s, std::string("off road over the ") + (left ? "left" : "right") +
                                 " edge of '" + l.exit_lane->id + "'");
      }
    }
  }
  if (off) m.off_road_m += step_m;
  // The safety driver's reset puts the car back on the lane.
  off_road_now_ = off && !assessment_.intervention;
}

std::string EpisodeRunner::stuck_detail(double t_s) const {
  char text[320];
  std::snprintf(text, sizeof text,
                "the ego has not moved %.1f m for %.1f s (since t = %.1f s), %.0f m along its "
                "%.0f m route",
                kMovedM, t_s - anchor_t_s_, anchor_t_s_, centre_proj_.s_m, path_.length_m());
  std::string out = text;
  if (!leader_id_.empty()) {
    std::snprintf(text, sizeof text, "; vehicle '%s' %.1f m ahead at %.1f m/s", leader_id_.c_str(),
                  leader_gap_m_, leader_speed_mps_);
    out += text;
  } else {
    out += "; no vehicle ahead in its lane";
  }
  if (next_crossing_ < route_lanes_.crossings().size()) {
    const RouteCrossing& c = route_lanes_.crossings()[next_crossing_];
    const double ahead = c.s_stop_m - (centre_proj_.s_m + 0.5 * options_.vehicle.length_m);
    if (ahead < 50 && !c.to_lane.empty()) {
      const LinkStatus link = link_status(*world_, c.from_lane, c.to_lane, false, 0);
      std::snprintf(text, sizeof text, "; the junction %.0f m ahead shows '%c' for '%s' -> '%s'",
                    ahead, link.state, c.from_lane.c_str(), c.to_lane.c_str());
      out += text;
    }
  }
  return out;
}

void EpisodeRunner::finish(double t_s) {
  EpisodeMetrics& m = result_.metrics;
  m.episodes = 1;
  m.traffic_removed = world_->traffic_removed();
  const bool unfinished = end_reason_ == "stuck" || end_reason_ == "time_limit";
  if (unfinished) {
    m.unfinished_episodes = 1;
    m.stuck_episodes = end_reason_ == "stuck" ? 1 : 0;
    // The safety driver would have had to take over: the final stationary time, and at
    // least one intervention's 6 s.
    m.unfinished_charged_s = std::max(6.0, t_s - anchor_t_s_);
  }
  // Route completion: the share of the episode's length driven before the end, or before the
  // first missed turn (CARLA ends a route that leaves its lanes; here the drive goes on, but
  // the rest does not count).
  const bool missed = first_missed_m_ >= 0;
  double rc = 1.0;
  if (end_reason_ == "route_end") {
    rc = missed ? first_missed_m_ / std::max(1.0, path_.length_m()) : 1.0;
  } else if (length_m_ > 0) {
    rc = (missed ? first_missed_m_ : m.distance_m) / length_m_;
  } else if (length_s_ > 0) {
    rc = (missed ? first_missed_s_ : t_s) / length_s_;
  }
  m.sum_route_completion = std::clamp(rc, 0.0, 1.0);
}

SteeringNoise::SteeringNoise(double std_per_m, double tau_s, std::uint64_t seed)
    : std_per_m_(std_per_m), tau_s_(tau_s), rng_(seed ^ 0xA5A5A5A5ull) {}

double SteeringNoise::perturb(double curvature_per_m, double dt_s) {
  const double a = dt_s / tau_s_;
  noise_ += -a * noise_ + std_per_m_ * std::sqrt(2.0 * a) * gauss_(rng_);
  return curvature_per_m + noise_;
}

}  // namespace alvinn::drive
