#include "drive/drivers/expert.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "drive/world/route_planner.h"
#include "drive/world/world.h"

namespace alvinn::drive {

double lookahead_m(const ExpertParams& p, double v) {
  return std::clamp(p.lookahead_min_m + p.lookahead_gain_s * v, p.lookahead_min_m,
                    p.lookahead_max_m);
}

double adaptive_lookahead_m(const ExpertParams& p, double v, const CurvatureProfile& c,
                            double s) {
  const double ld = lookahead_m(p, v);
  // A look-ahead near the radius cuts the corner: the target swings onto the arc while the
  // car is still on the straight. Short of it, pure pursuit follows the arc itself.
  const double kappa = c.max_between(s, s + ld, 0.5);
  if (kappa <= 1e-6) return ld;
  return std::clamp(p.curve_radius_fraction / kappa, std::min(p.lookahead_floor_m, ld), ld);
}

double pure_pursuit_curvature(const EgoPose& ego, Vec2 target) {
  const double dx = target.x - ego.x, dy = target.y - ego.y;
  const double c = std::cos(ego.heading_rad), s = std::sin(ego.heading_rad);
  // Target in the car's frame: x forward, y to the left.
  const double lx = c * dx + s * dy;
  const double ly = -s * dx + c * dy;
  const double d2 = lx * lx + ly * ly;
  if (d2 < 1e-9) return 0;
  return 2.0 * ly / d2;
}

void Expert::reset(std::uint64_t /*seed*/) {
  replanned_from_.clear();
  replanned_.clear();
  replan_edges_.clear();
}

const Path* Expert::replanned_path(const PolicyContext& ctx) {
  replanned_.clear();
  if (!params_.replan_off_route || ctx.world == nullptr || ctx.route_edges == nullptr ||
      ctx.route_edges->empty()) {
    return nullptr;
  }
  if (std::abs(ctx.on_route->lateral_m) <= params_.replan_offset_m) {
    replanned_from_.clear();  // back on the route
    return nullptr;
  }
  const RoadGraph& g = ctx.world->graph();
  const RoadNetwork& net = ctx.world->road_network();
  const LaneGeometry* lane = lane_at(net, {ctx.ego->x, ctx.ego->y}, ctx.ego->heading_rad);
  if (lane == nullptr) return nullptr;  // off the road: back to the route
  const LaneGeometry* ahead = lane_ahead(g, net, *lane);
  if (ahead == nullptr) return nullptr;
  const std::vector<std::string>& route = *ctx.route_edges;
  // Still on the route's edges (a lane change, a wide line through a curve): the route holds.
  if (std::find(route.begin(), route.end(), ahead->edge_id) != route.end()) {
    replanned_from_.clear();
    return nullptr;
  }
  if (ahead->edge_id != replanned_from_) {
    const std::size_t passed = std::min(ctx.route_leg, route.size() - 1);
    Replan r = replan_route(g, route, passed, ahead->edge_id, 300.0);
    if (r.route.empty()) return nullptr;
    replan_path_ = route_path(g, r.route, ahead->index);
    replan_curvature_ = CurvatureProfile(replan_path_);
    replan_proj_ = replan_path_.project({ctx.ego->x, ctx.ego->y});
    replan_edges_ = std::move(r.route);
    replanned_from_ = ahead->edge_id;
  } else {
    replan_proj_ = replan_path_.project_near({ctx.ego->x, ctx.ego->y}, replan_proj_, 60.0);
  }
  replanned_ = replan_edges_;
  return &replan_path_;
}

Action Expert::act(const Observation& /*obs*/, const PolicyContext& ctx) {
  ALVINN_CHECK(ctx.route && ctx.ego && ctx.on_route);
  if (const Path* replanned = replanned_path(ctx)) {
    const double ld =
        adaptive_lookahead_m(params_, ctx.ego->speed_mps, replan_curvature_, replan_proj_.s_m);
    Action a;
    a.curvature_per_m =
        pure_pursuit_curvature(*ctx.ego, replanned->point_at(replan_proj_.s_m + ld));
    a.who = Driver::kExpert;
    return a;
  }
  const CurvatureProfile* curv = ctx.curvature;
  if (!curv) {
    if (own_for_ != ctx.route || own_length_m_ != ctx.route->length_m()) {
      own_ = CurvatureProfile(*ctx.route);
      own_for_ = ctx.route;
      own_length_m_ = ctx.route->length_m();
    }
    curv = &own_;
  }
  const double ld = adaptive_lookahead_m(params_, ctx.ego->speed_mps, *curv, ctx.on_route->s_m);
  const Vec2 target = ctx.route->point_at(ctx.on_route->s_m + ld);
  Action a;
  a.curvature_per_m = pure_pursuit_curvature(*ctx.ego, target);
  a.who = Driver::kExpert;
  return a;
}

}  // namespace alvinn::drive
