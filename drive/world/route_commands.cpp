// Route commands from the planned route's geometry (route_commands.h).
#include "drive/world/route_commands.h"

#include <algorithm>
#include <cmath>

namespace alvinn::drive {
namespace {

// The point `d_m` of arc length from the start (from_end = false) or the end of a polyline.
Vec2 point_from(const std::vector<Vec2>& shape, double d_m, bool from_end) {
  const std::size_t n = shape.size();
  auto at = [&](std::size_t i) { return from_end ? shape[n - 1 - i] : shape[i]; };
  double left = d_m;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Vec2 a = at(i), b = at(i + 1);
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len >= left && len > 0) {
      const double t = left / len;
      return {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
    }
    left -= len;
  }
  return at(n - 1);
}

}  // namespace

const char* route_command_name(std::uint8_t code) {
  switch (code) {
    case 0:
      return "follow";
    case 1:
      return "left";
    case 2:
      return "right";
    case 3:
      return "straight";
    case 4:
      return "change_left";
    case 5:
      return "change_right";
    default:
      return "?";
  }
}

const char* route_place_name(RoutePlace p) {
  switch (p) {
    case RoutePlace::kTurn:
      return "turn";
    case RoutePlace::kJunctionStraight:
      return "junction_straight";
    case RoutePlace::kLaneChange:
      return "lane_change";
    case RoutePlace::kCurve:
      return "curve";
    case RoutePlace::kStraightRoad:
      return "straight_road";
  }
  return "?";
}

std::uint8_t command_for_categories(std::uint8_t code, int categories) {
  return code < categories ? code : static_cast<std::uint8_t>(RouteCommand::kFollowLane);
}

double lane_turn_rad(const LaneGeometry& in, const LaneGeometry& out, double chord_m) {
  if (in.shape.size() < 2 || out.shape.size() < 2) return 0;
  const Vec2 a1 = in.shape.back(), a0 = point_from(in.shape, chord_m, true);
  const Vec2 b0 = out.shape.front(), b1 = point_from(out.shape, chord_m, false);
  const double h_in = std::atan2(a1.y - a0.y, a1.x - a0.x);
  const double h_out = std::atan2(b1.y - b0.y, b1.x - b0.x);
  return wrap_angle(h_out - h_in);
}

RouteCommand command_for_turn(double turn_rad) {
  if (std::abs(turn_rad) < kStraightMaxRad) return RouteCommand::kStraight;
  return turn_rad > 0 ? RouteCommand::kLeft : RouteCommand::kRight;
}

RouteCommands::RouteCommands(const RoadGraph& g, const RoutePath& route) {
  const auto& legs = route.legs;
  for (const RouteLeg& leg : legs) {
    if (leg.change_begin_m < 0 || leg.change_end_m <= leg.change_begin_m || !leg.entry_lane ||
        !leg.exit_lane || leg.entry_lane->index == leg.exit_lane->index) {
      continue;
    }
    LaneChangeStretch c;
    c.s_begin_m = leg.change_begin_m;
    c.s_end_m = leg.change_end_m;
    c.left = leg.exit_lane->index > leg.entry_lane->index;
    c.lanes = std::abs(leg.exit_lane->index - leg.entry_lane->index);
    c.edge = leg.edge;
    changes_.push_back(c);
    // Its command: from kChangeLeadM before it (not before the edge begins) until it ends.
    CommandWindow w;
    w.s_begin_m = std::max(c.s_begin_m - kChangeLeadM, leg.s_begin_m);
    w.s_end_m = c.s_end_m;
    w.command = c.left ? RouteCommand::kChangeLeft : RouteCommand::kChangeRight;
    w.from_edge = w.to_edge = leg.edge;
    change_windows_.push_back(w);
  }
  double prev_end_m = 0;  // the previous junction's crossing ends here
  for (std::size_t i = 0; i + 1 < legs.size(); ++i) {
    const RouteLeg& leg = legs[i];
    const RouteLeg& next = legs[i + 1];
    const double crossed_m = next.s_begin_m;
    // Only where the route has a choice: the approach edge leads to more than one edge.
    if (g.successors(leg.edge, false).size() > 1 && leg.exit_lane && next.entry_lane) {
      CommandWindow w;
      w.turn_rad = lane_turn_rad(*leg.exit_lane, *next.entry_lane);
      w.command = command_for_turn(w.turn_rad);
      w.s_begin_m = std::max({leg.s_end_m - kCommandLeadM, prev_end_m, leg.change_end_m});
      w.s_end_m = std::max(crossed_m, w.s_begin_m);
      w.from_edge = leg.edge;
      w.to_edge = next.edge;
      windows_.push_back(w);
    }
    prev_end_m = crossed_m;
  }
}

RouteCommand RouteCommands::at(double s_m) const {
  // The first window (of the junctions', then of the lane changes') that ends after s.
  for (const std::vector<CommandWindow>* list : {&windows_, &change_windows_}) {
    auto it = std::upper_bound(list->begin(), list->end(), s_m,
                               [](double s, const CommandWindow& w) { return s < w.s_end_m; });
    if (it != list->end() && s_m >= it->s_begin_m) return it->command;
  }
  return RouteCommand::kFollowLane;
}

RoutePlace RouteCommands::place_at(double s_m, double abs_curvature_per_m) const {
  // The first window (stretch) whose end plus the tail lies after s.
  auto w = std::upper_bound(
      windows_.begin(), windows_.end(), s_m,
      [](double s, const CommandWindow& x) { return s < x.s_end_m + kPlaceTailM; });
  if (w != windows_.end() && s_m >= w->s_begin_m) {
    return w->command == RouteCommand::kStraight ? RoutePlace::kJunctionStraight
                                                 : RoutePlace::kTurn;
  }
  auto c = std::upper_bound(
      changes_.begin(), changes_.end(), s_m,
      [](double s, const LaneChangeStretch& x) { return s < x.s_end_m + kPlaceTailM; });
  if (c != changes_.end() && s_m >= c->s_begin_m) return RoutePlace::kLaneChange;
  return std::abs(abs_curvature_per_m) >= kPlaceCurveMinPerM ? RoutePlace::kCurve
                                                             : RoutePlace::kStraightRoad;
}

}  // namespace alvinn::drive
